//! Where the scan sits: the rigid pose and unit scale taking the person from the generic's frame
//! (millimetres, Y up, face toward +Z) into the scan's coordinates.

use glam::{Affine3A, EulerRot, Quat, Vec3};

use super::options::{Pose, SynthOptions};
use super::rng::Rng;

/// Largest rotation about each axis of a random pose, degrees.
pub const MAX_ROTATION_DEG: f32 = 25.0;
/// Largest translation along each axis of a random pose, millimetres.
pub const MAX_TRANSLATION_MM: f32 = 150.0;

/// The rotation and translation (millimetres) of the pose alone, without the unit scale.
pub fn rigid_motion(options: &SynthOptions) -> Affine3A {
    match options.pose {
        Pose::Frontal => Affine3A::IDENTITY,
        Pose::Random => {
            let mut rng = Rng::new(options.seed, 0x706f_7365);
            let angle = |rng: &mut Rng| (rng.signed() * MAX_ROTATION_DEG).to_radians();
            let (ax, ay, az) = (angle(&mut rng), angle(&mut rng), angle(&mut rng));
            let rotation = Quat::from_euler(EulerRot::ZYX, az, ay, ax);
            let translation =
                Vec3::new(rng.signed(), rng.signed(), rng.signed()) * MAX_TRANSLATION_MM;
            Affine3A::from_rotation_translation(rotation, translation)
        }
    }
}

/// `scan_from_person`: the pose followed by the change to the scan's units.
pub fn scan_from_person(options: &SynthOptions) -> Affine3A {
    Affine3A::from_scale(Vec3::splat(options.units.per_mm())) * rigid_motion(options)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::options::Units;

    #[test]
    fn a_random_pose_is_rigid_within_its_bounds_and_seeded() {
        let options = SynthOptions {
            seed: 4,
            pose: Pose::Random,
            ..Default::default()
        };
        let m = rigid_motion(&options);
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        assert!((scale - Vec3::ONE).abs().max_element() < 1e-5);
        let (z, y, x) = rotation.to_euler(EulerRot::ZYX);
        for a in [x, y, z] {
            assert!(a.abs() <= MAX_ROTATION_DEG.to_radians() + 1e-5);
        }
        assert!(rotation.angle_between(Quat::IDENTITY) > 1e-3);
        assert!(translation.abs().max_element() <= MAX_TRANSLATION_MM);
        let other = rigid_motion(&SynthOptions {
            seed: 5,
            ..options.clone()
        });
        assert_ne!(m, other);
        assert_eq!(m, rigid_motion(&options));
        let metres = scan_from_person(&SynthOptions {
            units: Units::M,
            ..options
        });
        let p = Vec3::new(10.0, -20.0, 30.0);
        assert!((metres.transform_point3(p) - m.transform_point3(p) / 1000.0).length() < 1e-6);
    }
}
