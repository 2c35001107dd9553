// Validates glTF / GLB files with the Khronos glTF-Validator (npm package gltf-validator, installed by
// .ci/run into .ci/node). Prints every error, warning and info; exits 1 when any file has an error.
// Usage: node .ci/validate-gltf.mjs FILE [FILE ...] [--expect-targets N]
import { readFileSync } from "node:fs";
import { basename } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("./node/node_modules/gltf-validator");

const args = process.argv.slice(2);
let expectTargets = null;
const files = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === "--expect-targets") expectTargets = Number(args[++i]);
  else files.push(args[i]);
}
if (files.length === 0) {
  console.error("usage: node .ci/validate-gltf.mjs FILE [FILE ...] [--expect-targets N]");
  process.exit(2);
}

const severity = ["error", "warning", "info", "hint"];
let failed = false;
for (const file of files) {
  const bytes = new Uint8Array(readFileSync(file));
  let report;
  try {
    report = await validator.validateBytes(bytes, { uri: basename(file), maxIssues: 0 });
  } catch (e) {
    console.error(`${file}: the validator could not read it: ${e}`);
    failed = true;
    continue;
  }
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(
    `${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints` +
      ` (glTF-Validator ${report.validatorVersion})`
  );
  for (const m of messages) {
    console.log(`  ${severity[m.severity] ?? m.severity}: ${m.code} at ${m.pointer ?? "-"}: ${m.message}`);
  }
  if (numErrors > 0) failed = true;
  // The morph targets every engine plays: count them and check their names are there.
  const json = JSON.parse(
    new TextDecoder().decode(bytes.subarray(20, 20 + new DataView(bytes.buffer).getUint32(12, true)))
  );
  for (const mesh of json.meshes ?? []) {
    const targets = mesh.primitives?.[0]?.targets?.length ?? 0;
    const names = mesh.extras?.targetNames ?? [];
    if (targets > 0) {
      console.log(`  mesh ${mesh.name}: ${targets} morph targets: ${names.join(", ")}`);
      if (names.length !== targets) {
        console.error(`  mesh ${mesh.name}: ${names.length} target names for ${targets} targets`);
        failed = true;
      }
      if (expectTargets !== null && targets !== expectTargets) {
        console.error(`  mesh ${mesh.name}: expected ${expectTargets} morph targets`);
        failed = true;
      }
    }
  }
}
process.exit(failed ? 1 : 0);
