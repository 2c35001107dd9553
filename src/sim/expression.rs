//! Expressions: named sets of muscle contractions, jaw opening and eyelid closure (paper §2: "at
//! the highest level, animation is controlled by expression commands"), and blending between them.
//!
//! Muscle keys are either a rig muscle's full name (`zygomaticus_major_left`) or a bare name that
//! stands for both sides (`zygomaticus_major` = `_left` and `_right`). The built-in expressions use
//! bare names of the generic rig's 23 muscles (the paper's, §2) and the Facial Action Coding
//! System's description of each emotion (Ekman & Friesen 1978): happiness AU 6 + 12, sadness
//! AU 1 + 4 + 15, surprise AU 1 + 2 + 5 + 26, fear AU 1 + 2 + 4 + 5 + 20 + 26, anger AU 4 + 7 + 23,
//! disgust AU 9 + 15 + 16, with the muscles that produce those action units; shouting opens the
//! jaw wide with the lips drawn back.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::error::SimError;

/// One facial expression: controls of the face at one instant.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Expression {
    /// Contraction in [0, 1] per muscle key (a full rig name or a bare name for both sides).
    #[serde(default)]
    pub muscles: BTreeMap<String, f32>,
    /// Jaw opening in degrees (clamped to the rig's `max_open_deg`).
    #[serde(default)]
    pub jaw_deg: f32,
    /// Eyelid closure: 0 as modelled, 1 closed, negative wider open (down to −0.5).
    #[serde(default)]
    pub eyelids: f32,
}

/// The built-in expression names: the paper's six (Fig. 9), fear, and neutral.
pub const EXPRESSION_NAMES: [&str; 8] = [
    "neutral",
    "happiness",
    "anger",
    "surprise",
    "sadness",
    "disgust",
    "shouting",
    "fear",
];

/// The built-in expression called `name`, if there is one.
pub fn by_name(name: &str) -> Option<Expression> {
    let (muscles, jaw_deg, eyelids): (&[(&str, f32)], f32, f32) = match name {
        "neutral" => (&[], 0.0, 0.0),
        // AU 6 (orbicularis oculi, cheek raiser) + AU 12 (zygomaticus major, lip-corner puller).
        "happiness" => (
            &[
                ("zygomaticus_major", 0.9),
                ("zygomaticus_minor", 1.0),
                ("levator_labii_superioris", 0.3),
                ("orbicularis_oculi", 0.5),
            ],
            3.0,
            0.2,
        ),
        // AU 4 (corrugator, brow lowerer) + AU 7 (lid tightener, here as partly closed lids: the
        // rig's orbicularis oculi pulls the lid skin off the eyeballs) + AU 23/24 (orbicularis
        // oris, lips tightened and pressed), with the nose wrinkled a little.
        "anger" => (
            &[
                ("corrugator_supercilii", 1.0),
                ("levator_labii_superioris_alaeque_nasi", 0.4),
                ("orbicularis_oris", 0.8),
                ("depressor_anguli_oris", 0.5),
            ],
            0.0,
            0.3,
        ),
        // AU 1 + 2 (frontalis, brows raised) + AU 5 (lids wide) + AU 26 (jaw drop).
        "surprise" => (
            &[("frontalis_inner", 1.0), ("frontalis_outer", 0.9)],
            14.0,
            -0.4,
        ),
        // AU 1 (inner brow raiser) + AU 4 (brow lowerer) + AU 15 (lip-corner depressor).
        "sadness" => (
            &[
                ("frontalis_inner", 1.0),
                ("corrugator_supercilii", 0.5),
                ("depressor_anguli_oris", 1.0),
                ("depressor_labii_inferioris", 0.2),
                ("orbicularis_oris", 0.3),
            ],
            0.0,
            0.35,
        ),
        // AU 9 (levator labii superioris alaeque nasi, nose wrinkler) + AU 10 + AU 15 + AU 16.
        "disgust" => (
            &[
                ("levator_labii_superioris_alaeque_nasi", 1.0),
                ("levator_labii_superioris", 1.0),
                ("corrugator_supercilii", 0.7),
                ("depressor_anguli_oris", 0.6),
                ("depressor_labii_inferioris", 0.5),
                ("orbicularis_oculi", 0.5),
            ],
            2.0,
            0.3,
        ),
        // A wide-open jaw with the upper lip raised, the lower lip pulled down, the corners back.
        "shouting" => (
            &[
                ("corrugator_supercilii", 0.6),
                ("levator_labii_superioris", 0.7),
                ("depressor_labii_inferioris", 0.8),
                ("risorius", 0.5),
                ("zygomaticus_major", 0.3),
                ("orbicularis_oculi", 0.3),
            ],
            22.0,
            0.1,
        ),
        // AU 1 + 2 + 4 (raised, drawn-together brows) + AU 5 + AU 20 (risorius, lip stretcher) + AU 26.
        "fear" => (
            &[
                ("frontalis_inner", 0.9),
                ("frontalis_outer", 0.5),
                ("corrugator_supercilii", 0.5),
                ("risorius", 0.8),
                ("depressor_labii_inferioris", 0.4),
            ],
            8.0,
            -0.4,
        ),
        _ => return None,
    };
    Some(Expression {
        muscles: muscles
            .iter()
            .map(|(k, v)| ((*k).to_string(), *v))
            .collect(),
        jaw_deg,
        eyelids,
    })
}

/// The built-in expression called `name`, or an error listing the known names.
pub fn require(name: &str) -> Result<Expression, SimError> {
    by_name(name).ok_or_else(|| SimError::UnknownExpression {
        name: name.to_string(),
        known: EXPRESSION_NAMES.join(", "),
    })
}

/// `a` at `t = 0`, `b` at `t = 1`, linear between (and beyond, for `t` outside [0, 1]); a muscle
/// missing from one side counts as relaxed there. A full name on one side and its bare name on the
/// other meet as the same muscle: the full key (which wins when the rig resolves both) blends from the
/// bare key's value, so a built-in expression fades into raw slider values without a jump.
pub fn blend(a: &Expression, b: &Expression, t: f32) -> Expression {
    let mut muscles = BTreeMap::new();
    for key in a.muscles.keys().chain(b.muscles.keys()) {
        let va = contraction_of(a, key);
        let vb = contraction_of(b, key);
        muscles.insert(key.clone(), va + (vb - va) * t);
    }
    Expression {
        muscles,
        jaw_deg: a.jaw_deg + (b.jaw_deg - a.jaw_deg) * t,
        eyelids: a.eyelids + (b.eyelids - a.eyelids) * t,
    }
}

/// The contraction `e` gives the muscle key `key`: its own entry, else for a sided name
/// (`…_left`, `…_right`) the bare name's, else relaxed.
fn contraction_of(e: &Expression, key: &str) -> f32 {
    if let Some(v) = e.muscles.get(key) {
        return *v;
    }
    key.strip_suffix("_left")
        .or_else(|| key.strip_suffix("_right"))
        .and_then(|bare| e.muscles.get(bare))
        .copied()
        .unwrap_or(0.0)
}

/// Parses `NAME=A,NAME=A,...` (the `--muscles` argument) into muscle keys and contractions.
pub fn parse_muscle_list(text: &str) -> Result<BTreeMap<String, f32>, SimError> {
    let mut out = BTreeMap::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item.split_once('=').ok_or_else(|| {
            SimError::Script(format!(
                "muscle setting `{item}` is not NAME=VALUE (e.g. zygomaticus_major=0.8)"
            ))
        })?;
        let value: f32 = value.trim().parse().map_err(|_| {
            SimError::Script(format!(
                "muscle setting `{item}`: `{}` is not a number",
                value.trim()
            ))
        })?;
        if !value.is_finite() {
            return Err(SimError::NotFinite {
                what: format!("contraction of {name}"),
                value,
            });
        }
        out.insert(name.trim().to_string(), value);
    }
    if out.is_empty() {
        return Err(SimError::Script(
            "no muscle settings given (expected NAME=VALUE,...)".to_string(),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_name_blends_into_its_sided_names_without_a_jump() {
        let smile = Expression {
            muscles: [("zygomaticus_major".to_string(), 0.8)]
                .into_iter()
                .collect(),
            ..Expression::default()
        };
        let sliders = Expression {
            muscles: [("zygomaticus_major_left".to_string(), 0.2)]
                .into_iter()
                .collect(),
            ..Expression::default()
        };
        // The full key wins when a rig resolves both, so it must start from the bare key's value.
        let start = blend(&smile, &sliders, 0.0);
        assert_eq!(start.muscles["zygomaticus_major_left"], 0.8);
        let mid = blend(&smile, &sliders, 0.5);
        assert!((mid.muscles["zygomaticus_major_left"] - 0.5).abs() < 1e-6);
        assert!((mid.muscles["zygomaticus_major"] - 0.4).abs() < 1e-6);
    }

    #[test]
    fn every_name_is_known_and_blending_reaches_both_ends() {
        for name in EXPRESSION_NAMES {
            assert!(by_name(name).is_some(), "{name}");
        }
        assert!(require("smirk").is_err());
        let a = require("happiness").unwrap();
        let b = require("surprise").unwrap();
        assert_eq!(blend(&a, &b, 0.0).jaw_deg, a.jaw_deg);
        let end = blend(&a, &b, 1.0);
        assert_eq!(end.jaw_deg, b.jaw_deg);
        assert_eq!(end.muscles["zygomaticus_major"], 0.0);
        assert_eq!(end.muscles["frontalis_inner"], 1.0);
        let mid = blend(&a, &b, 0.5);
        assert!((mid.muscles["zygomaticus_major"] - 0.45).abs() < 1e-6);
    }

    #[test]
    fn muscle_lists_parse_and_bad_ones_say_why() {
        let m = parse_muscle_list("zygomaticus_major=0.8, frontalis_inner_left=0.3").unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m["frontalis_inner_left"], 0.3);
        let e = parse_muscle_list("zygomaticus_major")
            .unwrap_err()
            .to_string();
        assert!(e.contains("NAME=VALUE"), "{e}");
        assert!(parse_muscle_list("a=x")
            .unwrap_err()
            .to_string()
            .contains("not a number"));
    }
}
