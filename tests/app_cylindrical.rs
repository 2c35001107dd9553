//! The Cylindrical tab on the fitted sample: the local stage in the (u, v) plane of Eq. 17. Hovering a
//! generic vertex names what it matched or why it is unmatched; a click selects it for the 3D view.
//! Needs a wgpu adapter (lavapipe will do); skipped with a notice without one unless
//! FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use egui::Event;
use facefit::adapt::local::VertexMatch;
use facefit::app::cylindrical_view::describe;
use facefit::app::Tab;

#[test]
fn hovering_a_vertex_tells_its_match_and_a_click_selects_it() {
    let Some(mut harness) = app_common::fitted_sample("app_cylindrical") else {
        return;
    };
    harness.state_mut().set_tab(Tab::Cylindrical);
    harness.run_steps(2);
    let (matched, unmatched, pos) = {
        let view = harness.state().cylindrical();
        let chart = view.chart().expect("the fit's chart");
        let adapted = harness.state().output().unwrap().adapted.clone().unwrap();
        assert_eq!(chart.matches, adapted.stages.vertex_matches);
        assert_eq!(chart.generic_uv.len(), adapted.model.skin.positions.len());
        // The sample has holes and a chin fold: every kind of vertex is there.
        let count = |f: fn(&VertexMatch) -> bool| chart.matches.iter().filter(|m| f(m)).count();
        assert!(count(|m| matches!(m, VertexMatch::Matched { .. })) > 2000);
        assert!(count(|m| matches!(m, VertexMatch::NoScan)) > 0);
        assert!(count(|m| matches!(m, VertexMatch::Inconsistent)) > 0);
        // The global stage brings the eye centres together in the chart (Eq. 15's intent).
        let iod = chart.key_points[0][0].distance(chart.key_points[0][1]);
        for k in 0..2 {
            let gap = chart.key_points[0][k].distance(chart.key_points[1][k]);
            assert!(gap < 0.01 * iod, "eye centre {k}: {gap} apart (IOD {iod})");
        }
        // A matched vertex near the middle of the face, away from its neighbours' hover radius.
        let middle = (chart.key_points[0][2] + chart.key_points[0][3]) * 0.5;
        let matched = (0..chart.generic_uv.len())
            .filter(|&i| matches!(chart.matches[i], VertexMatch::Matched { .. }))
            .min_by(|&a, &b| {
                let d = |i: usize| chart.generic_uv[i].distance(middle);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        let unmatched = chart
            .matches
            .iter()
            .position(|m| matches!(m, VertexMatch::NoScan))
            .unwrap();
        let pos = view.on_screen(chart.generic_uv[matched]).unwrap();
        (matched, unmatched, pos)
    };
    harness.input_mut().events.push(Event::PointerMoved(pos));
    harness.run_steps(2);
    assert_eq!(harness.state().cylindrical().hovered, Some(matched));
    app_common::click(&mut harness, pos);
    harness.run_steps(2);
    assert_eq!(harness.state().view3d().selected_vertex, Some(matched));

    let chart = harness.state().cylindrical().chart().unwrap();
    let told = describe(matched, chart.matches.get(matched));
    assert!(told.contains("on scan triangle"), "{told}");
    let told = describe(unmatched, chart.matches.get(unmatched));
    assert!(told.contains("no scan under it"), "{told}");
}
