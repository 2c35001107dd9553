//! The realistic synthetic family (`facefit synth`'s default): its persons are valid faces, its spread
//! and correlations are the ones docs/ACCURACY.md states, its asymmetry is 1–3 %, and its surface is
//! not a function over the generic's cylindrical chart. The uniform family stays as it was.

use facefit::model::shape::params::{
    designed_correlation, MODE_LOADINGS, PARAM_COUNT, PARAM_NAMES, SPREAD,
};
use facefit::model::shape::{FaceParams, FaceShape};
use facefit::synth::{Family, Person};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// Every parameter of persons `0..n` of the realistic family, as factors of the generic's.
fn factors(n: u64) -> Vec<[f32; PARAM_COUNT]> {
    let g = FaceParams::generic().values();
    (0..n)
        .map(|seed| {
            let p = FaceParams::realistic_person(seed).values();
            std::array::from_fn(|i| p[i] / g[i])
        })
        .collect()
}

fn mean(xs: &[f32]) -> f32 {
    xs.iter().sum::<f32>() / xs.len() as f32
}

fn sd(xs: &[f32]) -> f32 {
    let m = mean(xs);
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f32>() / (xs.len() - 1) as f32).sqrt()
}

fn correlation(a: &[f32], b: &[f32]) -> f32 {
    let (ma, mb) = (mean(a), mean(b));
    let cov: f32 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    cov / ((a.len() - 1) as f32 * sd(a) * sd(b))
}

fn column(rows: &[[f32; PARAM_COUNT]], i: usize) -> Vec<f32> {
    rows.iter().map(|r| r[i]).collect()
}

fn index(name: &str) -> usize {
    PARAM_NAMES.iter().position(|n| *n == name).unwrap()
}

#[test]
fn every_parameter_varies_by_five_to_eight_percent_around_the_generic() {
    let rows = factors(2000);
    for (i, name) in PARAM_NAMES.iter().enumerate() {
        let xs = column(&rows, i);
        let (m, s) = (mean(&xs), sd(&xs));
        assert!((m - 1.0).abs() < 0.005, "{name}: mean factor {m}");
        assert!((0.05..=0.08).contains(&s), "{name}: SD {s}");
        assert!(
            (s - SPREAD[i]).abs() < 0.004,
            "{name}: SD {s}, designed {}",
            SPREAD[i]
        );
        // The uniform family's ±20 % box, which every realistic person lies in.
        assert!(xs.iter().all(|x| (0.8..=1.2).contains(x)), "{name}");
    }
}

#[test]
fn the_modes_correlate_the_parameters_as_designed() {
    let rows = factors(2000);
    let col = |name: &str| column(&rows, index(name));
    // Each mode shows as a clear correlation of the parameters it loads.
    for (a, b) in [
        ("nose_height_mm", "nose_width_mm"),
        ("nose_height_mm", "nose_protrusion_mm"),
        ("nose_protrusion_mm", "cheekbone_prominence_mm"),
        ("jaw_width_mm", "lower_face_height_mm"),
        ("jaw_width_mm", "chin_projection_mm"),
        ("face_width_mm", "head_width_mm"),
    ] {
        let r = correlation(&col(a), &col(b));
        let designed = designed_correlation(index(a), index(b));
        assert!(designed > 0.3, "{a} ~ {b}: designed {designed}");
        assert!(
            (r - designed).abs() < 0.08,
            "{a} ~ {b}: {r}, designed {designed}"
        );
    }
    // Height against width: the facial index (n–gn / zy–zy) rises with the face's height and falls
    // with its width beyond what overall size explains.
    let height: Vec<f32> = rows
        .iter()
        .map(|r| {
            let g = FaceParams::generic();
            (r[index("nose_height_mm")] * g.nose_height_mm
                + r[index("upper_lip_height_mm")] * g.upper_lip_height_mm
                + r[index("lower_face_height_mm")] * g.lower_face_height_mm)
                / (g.nose_height_mm + g.upper_lip_height_mm + g.lower_face_height_mm)
        })
        .collect();
    let width = col("face_width_mm");
    let facial_index: Vec<f32> = height.iter().zip(&width).map(|(h, w)| h / w).collect();
    assert!(correlation(&facial_index, &height) > 0.5);
    assert!(correlation(&facial_index, &width) < -0.3);
    // Every pair, not only the chosen ones, matches the design.
    let mut worst = (0.0f32, 0, 0);
    for i in 0..PARAM_COUNT {
        for j in 0..i {
            let d = (correlation(&column(&rows, i), &column(&rows, j))
                - designed_correlation(i, j))
            .abs();
            if d > worst.0 {
                worst = (d, i, j);
            }
        }
    }
    assert!(
        worst.0 < 0.1,
        "{} ~ {}: off the design by {}",
        PARAM_NAMES[worst.1],
        PARAM_NAMES[worst.2],
        worst.0
    );
    // The forehead slope loads no mode: it is independent of the rest.
    assert!(MODE_LOADINGS[index("forehead_slope_deg")]
        .iter()
        .all(|l| *l == 0.0));
}

fn at(person: &Person, name: &str) -> Vec3 {
    person.point(FaceShape::landmark_chart(name).unwrap())
}

#[test]
fn left_and_right_differ_by_one_to_three_percent() {
    let mut range = (f32::MAX, 0.0f32);
    for seed in 0..200 {
        let person = Person::of_family(seed, Family::Realistic);
        for (left, right) in [
            ("left_eye_outer", "right_eye_outer"),
            ("mouth_left", "mouth_right"),
        ] {
            let (l, r) = (at(&person, left).x, -at(&person, right).x);
            assert!(l > 0.0 && r > 0.0);
            let asymmetry = (l - r).abs() / (0.5 * (l + r));
            range = (range.0.min(asymmetry), range.1.max(asymmetry));
            assert!(
                (0.0095..=0.0305).contains(&asymmetry),
                "seed {seed} {left}: {asymmetry}"
            );
        }
        // The eye corners' heights differ too, by at most 3 % of the inter-ocular distance.
        let iod = at(&person, "left_eye_outer").distance(at(&person, "right_eye_outer"));
        let lift = (at(&person, "left_eye_outer").y - at(&person, "right_eye_outer").y).abs();
        assert!(lift <= 0.03 * iod, "seed {seed}: {lift} mm");
        // The uniform family is mirror-symmetric.
        let uniform = Person::of_family(seed, Family::Uniform);
        let (l, r) = (
            at(&uniform, "left_eye_outer"),
            at(&uniform, "right_eye_outer"),
        );
        assert!((l.x + r.x).abs() < 1e-4 && (l.y - r.y).abs() < 1e-4);
    }
    println!("left/right asymmetry of the eye and mouth corners: {range:?}");
}

/// A chart grid of `n × m` points over the family's chart, and its triangles.
fn chart_grid(n: usize, m: usize) -> (Vec<Vec2>, Vec<[usize; 3]>) {
    let (lo, hi) = FaceShape::chart_bounds();
    let mut points = Vec::new();
    for j in 0..m {
        for i in 0..n {
            let t = Vec2::new(i as f32 / (n - 1) as f32, j as f32 / (m - 1) as f32);
            points.push(lo + (hi - lo) * t);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..m - 1 {
        for i in 0..n - 1 {
            let a = j * n + i;
            triangles.push([a, a + 1, a + n + 1]);
            triangles.push([a, a + n + 1, a + n]);
        }
    }
    (points, triangles)
}

#[test]
fn persons_are_valid_faces_with_their_features_in_order() {
    let (chart, triangles) = chart_grid(81, 71);
    let failures: Vec<String> = (0..200u64)
        .into_par_iter()
        .filter_map(|seed| {
            let person = Person::of_family(seed, Family::Realistic);
            // Down the midline, the features in anatomical order.
            let levels = [
                "gnathion",
                "pogonion",
                "labrale_inferius",
                "stomion",
                "labrale_superius",
                "subnasale",
                "pronasale",
                "nasion",
            ];
            let ys: Vec<f32> = levels.iter().map(|n| at(&person, n).y).collect();
            if !ys.windows(2).all(|w| w[0] < w[1]) {
                return Some(format!("seed {seed}: levels {ys:?}"));
            }
            // Across the face, eye corners and mouth corners in order; the nose tip foremost.
            for side in [1.0f32, -1.0] {
                let name = |l: &str, r: &str| {
                    if side > 0.0 {
                        l.to_owned()
                    } else {
                        r.to_owned()
                    }
                };
                let en = at(&person, &name("left_eye_inner", "right_eye_inner")).x * side;
                let ex = at(&person, &name("left_eye_outer", "right_eye_outer")).x * side;
                let ch = at(&person, &name("mouth_left", "mouth_right")).x * side;
                if !(0.0 < en && en < ch && ch < ex) {
                    return Some(format!("seed {seed}: en {en} ch {ch} ex {ex}"));
                }
            }
            let tip = at(&person, "pronasale").z;
            let names = facefit::model::build::EVALUATION_POINTS;
            if names
                .iter()
                .filter(|n| **n != "pronasale")
                .any(|n| at(&person, n).z >= tip)
            {
                return Some(format!("seed {seed}: a point before the nose tip"));
            }
            // No fold: every triangle of the person keeps the orientation it has on the parametric face
            // it is made from (which the uniform family's tests check is a valid face).
            let warped: Vec<Vec3> = chart.iter().map(|&c| person.point(c)).collect();
            let plain: Vec<Vec3> = chart.iter().map(|&c| person.shape.point(c)).collect();
            let normal = |p: &[Vec3], [a, b, c]: [usize; 3]| (p[b] - p[a]).cross(p[c] - p[a]);
            let flipped = triangles
                .iter()
                .filter(|&&t| normal(&warped, t).dot(normal(&plain, t)) <= 0.0)
                .count();
            if flipped > 0 {
                return Some(format!("seed {seed}: {flipped} folded triangles"));
            }
            // The departure from the parametric face stays small: a few millimetres.
            let worst = warped
                .iter()
                .zip(&plain)
                .map(|(a, b)| a.distance(*b))
                .fold(0.0f32, f32::max);
            (worst > 8.0).then(|| format!("seed {seed}: moved {worst} mm"))
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_truth_chart_is_not_the_generic_cylinder() {
    // On the uniform family a chart row is a level section of the head (the person warp maps chart
    // height to height alone, and angle to angle): the cylinder paper mode projects along. On the
    // realistic family the same row rises and falls by millimetres, and each anatomical point slides
    // along the surface off the parametric face's position.
    let row: Vec<Vec2> = (-30..=30)
        .map(|i| Vec2::new(i as f32 * 2.0, -20.0))
        .collect();
    let spread = |person: &Person| {
        let ys: Vec<f32> = row.iter().map(|&c| person.point(c).y).collect();
        ys.iter().cloned().fold(f32::MIN, f32::max) - ys.iter().cloned().fold(f32::MAX, f32::min)
    };
    let mut slides = Vec::new();
    for seed in 0..50 {
        assert!(spread(&Person::of_family(seed, Family::Uniform)) < 1e-3);
        let person = Person::of_family(seed, Family::Realistic);
        assert!(spread(&person) > 0.2, "seed {seed}: {}", spread(&person));
        for name in facefit::model::build::EVALUATION_POINTS {
            let c = FaceShape::landmark_chart(name).unwrap();
            let d = person.point(c) - person.shape.point(c);
            let n = person.shape.normal(c);
            slides.push((d - n * d.dot(n)).length());
        }
    }
    let rms = (slides.iter().map(|s| s * s).sum::<f32>() / slides.len() as f32).sqrt();
    println!("tangential slide of the evaluation points: RMS {rms} mm");
    assert!((0.7..4.0).contains(&rms), "tangential slide RMS {rms} mm");
}

#[test]
fn the_uniform_family_is_the_one_of_earlier_figures() {
    for seed in [1, 5, 9] {
        let person = Person::of_family(seed, Family::Uniform);
        assert_eq!(person.shape.params, FaceParams::person(seed));
        assert!(person.warp.is_none());
        let c = Vec2::new(12.0, -30.0);
        assert_eq!(
            person.point(c),
            FaceShape::new(FaceParams::person(seed)).point(c)
        );
    }
    assert_eq!(
        facefit::synth::SynthOptions::default().family,
        Family::Realistic
    );
}
