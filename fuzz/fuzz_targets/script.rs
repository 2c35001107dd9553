//! The animation script reader (`facefit-animation/1`): a parsed script plays back: its frame count
//! is computable and every sampled control is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;

use facefit::sim::script::Script;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let script = match Script::parse(text, "fuzz.json") {
        Ok(s) => s,
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.contains("fuzz.json"), "{shown}");
            return;
        }
    };
    let frames = script.frame_count();
    assert!(frames >= 1);
    let duration = script.duration();
    let mut times = vec![-1.0, 0.0, duration * 0.5, duration, duration + 1.0];
    times.extend(script.keyframes.iter().map(|k| k.time));
    times.extend((0..frames.min(64)).map(|f| f as f32 / script.fps));
    for t in times {
        let e = script.sample(t);
        assert!(
            e.jaw_deg.is_finite()
                && e.eyelids.is_finite()
                && e.muscles.values().all(|v| v.is_finite()),
            "non-finite controls at t = {t}: {e:?}"
        );
    }
});
