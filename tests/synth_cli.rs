//! `facefit synth` as a user runs it (DESIGN §5): the files, the summary line, clear refusals.

use std::process::Command;

fn facefit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_facefit"))
}

#[test]
fn synth_writes_the_scan_folder_and_one_summary_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scan");
    let run = facefit()
        .args([
            "synth",
            "--seed",
            "2",
            "--triangles",
            "10000",
            "--holes",
            "--noise",
            "0.1",
        ])
        .args(["--pose", "random", "--units", "m", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    for name in [
        "scan.obj",
        "scan.mtl",
        "reflectance.png",
        "landmarks.json",
        "truth.json",
        "truth_surface.obj",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let summary: Vec<&str> = stderr.lines().filter(|l| l.starts_with("synth:")).collect();
    assert_eq!(summary.len(), 1, "{stderr}");
    assert!(summary[0].contains("units m"), "{}", summary[0]);
    assert!(run.stdout.is_empty(), "nothing on stdout");
    let truth = facefit::synth::Truth::load(&out.join("truth.json")).unwrap();
    assert_eq!(truth.units, "m");
    assert!(truth.iod().unwrap() < 0.1, "an IOD in metres");
}

#[test]
fn synth_refuses_a_density_out_of_range_with_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    for bad in [
        ["--triangles", "500"],
        ["--noise", "-1"],
        ["--pose", "sideways"],
    ] {
        let run = facefit()
            .arg("synth")
            .args(bad)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert!(!run.status.success(), "{bad:?} accepted");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(
            stderr.lines().next().unwrap_or("").contains("error"),
            "{stderr}"
        );
    }
}
