//! Muscle force fields: Waters-style linear muscles and elliptical sphincters (paper §2 and §3.4,
//! after Waters 1987 and Zhang et al. 2003).
//!
//! Each muscle's *zone of influence* is computed once, on the rest skin, as a weight in [0, 1] per
//! vertex (on an adapted model: its generic's zone, vertex for vertex; see `MuscleField::new`). A contraction `c ∈ [0, 1]` then pulls every vertex of the zone with the force
//! `c · strength · muscle_force · weight · area_weight`, in units of the edge stiffness (so the same
//! contraction moves a face by the same fraction of its IOD whatever its size), toward
//! - the attachment point, for a linear muscle (the attachment follows the mandible when it lies on
//!   it, as the depressors' do), within the skin's tangent plane at the vertex (the muscle drags the
//!   skin over the skull rather than pressing it into the bone);
//! - the epicentre, within the ellipse's plane, for a sphincter.
//!
//! Linear zone (Waters 1987): with `A` the attachment, `I` the insertion, `L = |I − A|`, a vertex at
//! distance `D` from `A` and at angle `μ` from the fibre `A → I`:
//! angular fall-off `cos(μ/Ω · π/2)` inside the half-angle `Ω`, zero outside;
//! radial fall-off `cos((1 − D/R_s) · π/2)` up to `R_s` and `cos((D − R_s)/(R_f − R_s) · π/2)` from
//! `R_s` to `R_f`, zero beyond, where `R_s`, `R_f` are the rig's fractions of `L`.
//!
//! Sphincter zone: in the ellipse frame `(o; e_a, e_b)` of Eqs. 27–30 (the axes point from the
//! epicentre to `m^a` and `m^b`, so any orientation of an adapted model works), with
//! `ρ² = (s/a)² + (t/b)²`: the weight rises from 0 at the epicentre (where "toward the centre" has no
//! direction) to 1 at `ρ = 0.3`, stays 1 out to the ring `ρ = 1` and falls to 0 at `ρ = 1.3`. Skin
//! farther than `max(a, b)` from the ellipse's plane is outside the zone. A sphincter that is its own
//! mirror image (the mouth's) takes its plane facing the skin around it, so its zone is symmetric.

use std::f64::consts::FRAC_PI_2;

use glam::{DMat3, DVec3};

use super::align::{similarity, Similarity};
use super::error::SimError;
use super::pose::JawPose;
use super::skin::{Pull, SimFrame, Skin};
use crate::geom::TriMesh;
use crate::io::rig::{Muscle, Rig, RigReference, SphincterMuscle};

/// Where a muscle pulls toward.
#[derive(Clone, Debug, PartialEq)]
enum Pole {
    /// A linear muscle's attachment (simulation coordinates), and whether it rides on the mandible.
    Attachment { point: DVec3, on_jaw: bool },
    /// A sphincter's epicentre and its ellipse plane's unit normal; `follows_jaw` for the mouth's,
    /// whose centre moves half as far as the chin when the jaw opens.
    Epicentre {
        point: DVec3,
        normal: DVec3,
        follows_jaw: bool,
    },
}

/// One muscle's zone and pole.
#[derive(Clone, Debug, PartialEq)]
struct Zone {
    name: String,
    strength: f64,
    pole: Pole,
    /// `(vertex, weight · area_weight)` for every vertex with a positive weight.
    vertices: Vec<(u32, f64)>,
}

/// The muscle layer of one model, ready to turn contractions into forces on the skin.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleField {
    zones: Vec<Zone>,
    force_scale: f64,
}

impl MuscleField {
    /// Builds the zones of `rig`'s muscles on `skin`'s rest shape. `jaw` and `skull` decide which
    /// attachments ride on the mandible (the nearer bone); `force_scale` is the force of a muscle
    /// of strength 1 at full contraction on a vertex of mean area (edge-stiffness units).
    ///
    /// With `reference` (an adapted model's generic, `Rig::reference`) each zone is the generic's,
    /// vertex for vertex: taken with the generic's muscle on the generic's skin, laid onto this one
    /// by the similarity of the two rest skins. Eqs. 21–28 carry the muscle points with the skin,
    /// but a zone taken afresh on the adapted skin gains and loses vertices at its rim wherever the
    /// fit moved the skin against the muscle (depressor anguli oris took the skin under a
    /// synthetic person's mouth corner at half weight where the generic's zone gave it none), and
    /// the same contraction then moved the two faces differently. The poles (attachments,
    /// epicentres) stay the adapted ones, so the pulls point as the adapted anatomy says.
    pub fn new(
        rig: &Rig,
        skin_mesh: &TriMesh,
        skin: &Skin,
        skull: &TriMesh,
        jaw: &TriMesh,
        force_scale: f64,
        reference: Option<&RigReference>,
    ) -> Result<Self, SimError> {
        let frame = skin.frame();
        let rest = skin.rest_sim();
        let space = ZoneSpace::new(rig, skin_mesh, rest, frame, reference);
        let mut zones = Vec::with_capacity(rig.muscles.len());
        for (k, muscle) in rig.muscles.iter().enumerate() {
            let zone_muscle = space.muscles.map_or(muscle, |m| &m[k]);
            let zone = match (muscle, zone_muscle) {
                (Muscle::Linear(m), Muscle::Linear(z)) => {
                    // Both insertions index this skin's triangles (the reference shares them).
                    surface_point(skin_mesh, &m.insertion, frame, &m.name)?;
                    surface_point(skin_mesh, &z.insertion, frame, &z.name)?;
                    let insertion = space.point(
                        z.insertion
                            .position(&space.skin, &skin_mesh.triangles)
                            .to_array(),
                    );
                    let attachment = frame.to_sim(glam::Vec3::from(m.attachment));
                    let on_jaw =
                        nearest_distance(jaw, m.attachment) < nearest_distance(skull, m.attachment);
                    let weights = linear_weights(
                        &space.rest,
                        space.point(z.attachment),
                        insertion,
                        f64::from(z.influence_angle_deg).to_radians(),
                        f64::from(z.falloff_start),
                        f64::from(z.falloff_end),
                    );
                    Zone {
                        name: m.name.clone(),
                        strength: f64::from(m.strength),
                        pole: Pole::Attachment {
                            point: attachment,
                            on_jaw,
                        },
                        vertices: weights,
                    }
                }
                (Muscle::Sphincter(m), Muscle::Sphincter(z)) => {
                    let (o, e_a, e_b) = sphincter_frame(
                        m,
                        skin,
                        rest,
                        |p| frame.to_sim(glam::Vec3::from(p)),
                        1.0 / frame.length,
                    )?;
                    let (zo, ze_a, ze_b) =
                        sphincter_frame(z, skin, &space.rest, |p| space.point(p), space.length)?;
                    Zone {
                        name: m.name.clone(),
                        strength: f64::from(m.strength),
                        pole: Pole::Epicentre {
                            point: o,
                            normal: e_a.cross(e_b),
                            follows_jaw: m.region == "mouth",
                        },
                        vertices: sphincter_weights(
                            &space.rest,
                            zo,
                            ze_a,
                            ze_b,
                            f64::from(z.semi_axis_a) * space.length,
                            f64::from(z.semi_axis_b) * space.length,
                        ),
                    }
                }
                _ => unreachable!("ZoneSpace keeps a reference only when its muscles' kinds match"),
            };
            let vertices = zone
                .vertices
                .iter()
                .map(|&(v, w)| (v, w * skin.area_weight(v as usize)))
                .collect();
            zones.push(Zone { vertices, ..zone });
        }
        Ok(Self { zones, force_scale })
    }

    /// Number of muscles (the rig's order).
    pub fn len(&self) -> usize {
        self.zones.len()
    }

    /// True when the rig has no muscles.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// The muscles' names in the rig's order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.zones.iter().map(|z| z.name.as_str())
    }

    /// The skin vertices muscle `index` acts on with their zone weights times area weights.
    pub fn zone(&self, index: usize) -> &[(u32, f64)] {
        self.zones
            .get(index)
            .map(|z| z.vertices.as_slice())
            .unwrap_or(&[])
    }

    /// The muscle forces for `contractions` (one per muscle, clamped to [0, 1]) with the mandible
    /// at `jaw`, on `skin` (whose tissue pose must already be set: linear muscles pull within each
    /// vertex's tangent plane).
    pub fn pulls(&self, contractions: &[f32], jaw: &JawPose, skin: &Skin) -> Vec<Pull> {
        let frame = skin.frame();
        let to_model = |p: DVec3| frame.origin + p * frame.length;
        let to_sim = |p: DVec3| (p - frame.origin) / frame.length;
        let jaw_from_rest = jaw.transform(1.0);
        let half_jaw = jaw.transform(0.5);
        let mut pulls = Vec::new();
        for (zone, &c) in self.zones.iter().zip(contractions) {
            let c = f64::from(c);
            if c.is_nan() || c <= 0.0 {
                continue;
            }
            let c = c.min(1.0);
            let (toward, plane_normal) = match &zone.pole {
                Pole::Attachment { point, on_jaw } => {
                    let p = if *on_jaw {
                        to_sim(jaw_from_rest.transform_point3(to_model(*point)))
                    } else {
                        *point
                    };
                    (p, None)
                }
                Pole::Epicentre {
                    point,
                    normal,
                    follows_jaw,
                } => {
                    if *follows_jaw {
                        let p = to_sim(half_jaw.transform_point3(to_model(*point)));
                        (
                            p,
                            Some(half_jaw.transform_vector3(*normal).normalize_or(*normal)),
                        )
                    } else {
                        (*point, Some(*normal))
                    }
                }
            };
            let scale = c * zone.strength * self.force_scale;
            for &(vertex, w) in &zone.vertices {
                pulls.push(Pull {
                    vertex,
                    toward,
                    magnitude: scale * w,
                    // A linear muscle lies beneath the skin, nearly parallel to it: it drags the
                    // skin along the skull, it does not press it into the bone (which would crumple
                    // the sheet around the attachment).
                    plane_normal: plane_normal.or(Some(skin.tissue_normal(vertex as usize))),
                });
            }
        }
        pulls
    }
}

/// Where the zones are taken: this skin with its own muscles, or its reference's skin and muscles
/// laid onto it (simulation coordinates either way).
struct ZoneSpace<'a> {
    /// The zones' rest skin, simulation coordinates.
    rest: Vec<DVec3>,
    /// The zones' skin in the muscles' coordinates (for their surface points).
    skin: Vec<glam::Vec3>,
    /// The reference's muscles, or `None` for the rig's own.
    muscles: Option<&'a [Muscle]>,
    /// From the muscles' coordinates to simulation coordinates.
    map: Similarity,
    /// The simulation length of one unit of the muscles' coordinates.
    length: f64,
}

impl<'a> ZoneSpace<'a> {
    fn new(
        rig: &Rig,
        skin_mesh: &TriMesh,
        rest: &[DVec3],
        frame: SimFrame,
        reference: Option<&'a RigReference>,
    ) -> Self {
        let own = || Self {
            rest: rest.to_vec(),
            skin: skin_mesh.positions.clone(),
            muscles: None,
            map: Similarity {
                rotation: DMat3::IDENTITY,
                scale: 1.0 / frame.length,
                translation: -frame.origin / frame.length,
            },
            length: 1.0 / frame.length,
        };
        let Some(reference) = reference else {
            return own();
        };
        let kinds_match = reference.muscles.len() == rig.muscles.len()
            && reference.muscles.iter().zip(&rig.muscles).all(|(a, b)| {
                a.name() == b.name()
                    && matches!(
                        (a, b),
                        (Muscle::Linear(_), Muscle::Linear(_))
                            | (Muscle::Sphincter(_), Muscle::Sphincter(_))
                    )
            });
        let skin: Vec<glam::Vec3> = reference
            .skin
            .iter()
            .map(|p| glam::Vec3::from(*p))
            .collect();
        if !kinds_match || skin.len() != rest.len() {
            return own();
        }
        let rest_f: Vec<glam::Vec3> = rest.iter().map(|p| p.as_vec3()).collect();
        let Some(map) = similarity(&skin, &rest_f) else {
            return own();
        };
        Self {
            rest: skin.iter().map(|p| map.point(p.as_dvec3())).collect(),
            skin,
            muscles: Some(&reference.muscles),
            map,
            length: map.scale,
        }
    }

    /// A point in the muscles' coordinates, in simulation coordinates.
    fn point(&self, p: [f32; 3]) -> DVec3 {
        self.map.point(glam::Vec3::from(p).as_dvec3())
    }
}

/// A sphincter's epicentre and ellipse axes `(o, e_a, e_b)` on the rest skin `rest`, its points
/// taken there by `to_sim` and its semi-axes scaled by `length`.
fn sphincter_frame(
    m: &SphincterMuscle,
    skin: &Skin,
    rest: &[DVec3],
    to_sim: impl Fn([f32; 3]) -> DVec3,
    length: f64,
) -> Result<(DVec3, DVec3, DVec3), SimError> {
    let o = to_sim(m.centre);
    let pa = to_sim(m.axis_point_a);
    let pb = to_sim(m.axis_point_b);
    let a = f64::from(m.semi_axis_a) * length;
    let b = f64::from(m.semi_axis_b) * length;
    if !(a > 0.0 && b > 0.0) {
        return Err(SimError::BadSkin(format!(
            "sphincter {} has semi-axes {} and {}; both must be positive",
            m.name, m.semi_axis_a, m.semi_axis_b
        )));
    }
    if m.mirror.is_none() {
        // Its own mirror image (the mouth's): `m^a` lies back on the curved skin, and a plane
        // through it would lean to that side. The plane faces along the skin's mean normal around
        // the epicentre instead, `e_b` in it, then `e_a`.
        let reach = a.max(b);
        let facing = rest
            .iter()
            .enumerate()
            .filter(|(_, p)| p.distance(o) <= reach)
            .map(|(v, _)| skin.tissue_normal(v))
            .sum::<DVec3>()
            .normalize_or(DVec3::Z);
        let reject = |v: DVec3, n: DVec3| v - n * v.dot(n);
        let e_b = reject(pb - o, facing).normalize_or(DVec3::Y);
        let e_a = reject(reject(pa - o, facing), e_b).normalize_or(DVec3::X);
        Ok((o, e_a, e_b))
    } else {
        let e_a = (pa - o).normalize_or(DVec3::X);
        let e_b = ((pb - o) - e_a * (pb - o).dot(e_a)).normalize_or(DVec3::Y);
        Ok((o, e_a, e_b))
    }
}

fn surface_point(
    mesh: &TriMesh,
    point: &crate::geom::SurfacePoint,
    frame: SimFrame,
    name: &str,
) -> Result<DVec3, SimError> {
    if point.triangle as usize >= mesh.triangles.len() {
        return Err(SimError::OutOfRange {
            what: format!("muscle {name} insertion triangle"),
            index: point.triangle,
            count: mesh.triangles.len(),
        });
    }
    Ok(frame.to_sim(point.position(&mesh.positions, &mesh.triangles)))
}

fn nearest_distance(mesh: &TriMesh, p: [f32; 3]) -> f32 {
    let p = glam::Vec3::from(p);
    mesh.positions
        .iter()
        .map(|q| q.distance_squared(p))
        .fold(f32::INFINITY, f32::min)
        .sqrt()
}

/// Waters' zone weights of a linear muscle (see the module doc).
fn linear_weights(
    rest: &[DVec3],
    attachment: DVec3,
    insertion: DVec3,
    half_angle: f64,
    falloff_start: f64,
    falloff_end: f64,
) -> Vec<(u32, f64)> {
    let fibre = insertion - attachment;
    let length = fibre.length();
    if length <= 0.0 || half_angle <= 0.0 {
        return Vec::new();
    }
    let axis = fibre / length;
    let r_s = (falloff_start * length).max(1e-9);
    let r_f = (falloff_end * length).max(r_s);
    rest.iter()
        .enumerate()
        .filter_map(|(k, &p)| {
            let d = p - attachment;
            let dist = d.length();
            if dist <= 0.0 || dist > r_f {
                return None;
            }
            let mu = (d.dot(axis) / dist).clamp(-1.0, 1.0).acos();
            if mu >= half_angle {
                return None;
            }
            let angular = (mu / half_angle * FRAC_PI_2).cos();
            let radial = if dist <= r_s {
                ((1.0 - dist / r_s) * FRAC_PI_2).cos()
            } else if r_f > r_s {
                ((dist - r_s) / (r_f - r_s) * FRAC_PI_2).cos()
            } else {
                0.0
            };
            let w = angular * radial;
            (w > 1e-4).then_some((k as u32, w))
        })
        .collect()
}

/// Elliptical zone weights of a sphincter (see the module doc).
fn sphincter_weights(
    rest: &[DVec3],
    o: DVec3,
    e_a: DVec3,
    e_b: DVec3,
    a: f64,
    b: f64,
) -> Vec<(u32, f64)> {
    let normal = e_a.cross(e_b);
    let depth_limit = a.max(b);
    rest.iter()
        .enumerate()
        .filter_map(|(k, &p)| {
            let d = p - o;
            if d.dot(normal).abs() > depth_limit {
                return None;
            }
            let s = d.dot(e_a) / a;
            let t = d.dot(e_b) / b;
            let rho = (s * s + t * t).sqrt();
            let w = sphincter_profile(rho);
            (w > 1e-4).then_some((k as u32, w))
        })
        .collect()
}

/// The sphincter's weight at normalised elliptical radius `rho`.
fn sphincter_profile(rho: f64) -> f64 {
    const INNER: f64 = 0.3;
    const OUTER: f64 = 1.3;
    if rho < INNER {
        (rho / INNER * FRAC_PI_2).sin()
    } else if rho <= 1.0 {
        1.0
    } else if rho < OUTER {
        ((rho - 1.0) / (OUTER - 1.0) * FRAC_PI_2).cos()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_zone_is_a_cone_with_radial_falloff() {
        let a = DVec3::ZERO;
        let i = DVec3::new(1.0, 0.0, 0.0);
        let pts = vec![
            DVec3::new(0.8, 0.0, 0.0),  // on the fibre, inside R_s
            DVec3::new(1.0, 0.05, 0.0), // near the insertion
            DVec3::new(0.5, 0.5, 0.0),  // 45°: outside a 30° cone
            DVec3::new(2.0, 0.0, 0.0),  // beyond R_f
        ];
        let w = linear_weights(&pts, a, i, 30f64.to_radians(), 0.8, 1.5);
        let ids: Vec<u32> = w.iter().map(|(k, _)| *k).collect();
        assert_eq!(ids, vec![0, 1]);
        assert!((w[0].1 - 1.0).abs() < 1e-9);
        assert!(w[1].1 < 1.0 && w[1].1 > 0.5);
    }

    #[test]
    fn sphincter_profile_is_a_ring() {
        assert_eq!(sphincter_profile(0.0), 0.0);
        assert_eq!(sphincter_profile(0.7), 1.0);
        assert!(sphincter_profile(1.15) > 0.0 && sphincter_profile(1.15) < 1.0);
        assert_eq!(sphincter_profile(1.4), 0.0);
    }
}
