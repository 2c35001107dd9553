// Loads a facefit glTF in three.js in headless Chromium (driven by playwright-core), checks that its ARKit
// morph targets are there by name, plays a short script of ARKit weights on them (or holds one pose), and
// saves the frame. Prints the page's result as JSON; exits 1 unless it is ok.
//
//   node .ci/threejs/run.mjs FACE.glb OUT.png [POSE_JSON]
import { chromium } from "playwright-core";
import { createServer } from "node:http";
import { readFile } from "node:fs/promises";
import { dirname, extname, join } from "node:path";
import { fileURLToPath } from "node:url";

const [glb, out, pose] = process.argv.slice(2);
if (!glb || !out) {
  console.error("usage: node run.mjs FACE.glb OUT.png [POSE_JSON]");
  process.exit(2);
}
const here = dirname(fileURLToPath(import.meta.url));
const files = {
  "/check.html": join(here, "check.html"),
  "/face.glb": glb,
};
const types = { ".html": "text/html", ".js": "text/javascript", ".glb": "model/gltf-binary" };
const server = createServer(async (req, res) => {
  const path = new URL(req.url, "http://x").pathname;
  const file = files[path] ?? (path.startsWith("/three/") ? join(here, "node_modules", path) : null);
  try {
    const body = await readFile(file);
    res.writeHead(200, { "content-type": types[extname(file)] ?? "application/octet-stream" });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const url = `http://127.0.0.1:${server.address().port}/check.html` + (pose ? `?pose=${encodeURIComponent(pose)}` : "");
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
});
let result;
try {
  const page = await browser.newPage({ viewport: { width: 640, height: 720 } });
  page.on("pageerror", (e) => console.error(`page error: ${e}`));
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById("result").textContent !== "pending", null, { timeout: 60000 });
  result = JSON.parse(await page.textContent("#result"));
  await page.screenshot({ path: out });
} finally {
  await browser.close();
  server.close();
}
const { names, ...shown } = result;
console.log(JSON.stringify(shown));
process.exit(result.ok ? 0 : 1);
