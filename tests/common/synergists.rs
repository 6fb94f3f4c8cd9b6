//! Many-synergist versions of the bundled planar arm, made in the tests (never checked in):
//! each of its six muscles copied k times, the copies' attachments jittered by a few
//! millimetres and Fmax shared out, as a shoulder's many elements share one anatomical muscle.

use myoinverse::model::spec::{DynamicsSpec, ModelSpec, PathSpec};
use myoinverse::model::Positive;
use myoinverse::{Model, Motion};

/// The planar arm's model file.
pub const PLANAR_ARM: &str = "models/planar_arm/planar_arm.ron";

/// A small deterministic generator (xorshift64*), uniform in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The planar arm with each muscle copied `copies` times: copy c of muscle `m` is `m_c`, its
/// attachments moved by up to `jitter` (m) along each axis, its Fmax the original's / copies.
pub fn planar_arm_copies(copies: usize, jitter: f64, seed: u64) -> Model {
    Model::from_spec(planar_arm_copies_spec(copies, jitter, seed), PLANAR_ARM).unwrap()
}

/// The model file's contents of [`planar_arm_copies`] (its skeleton is the planar arm's URDF,
/// `planar_arm.urdf` beside the file).
pub fn planar_arm_copies_spec(copies: usize, jitter: f64, seed: u64) -> ModelSpec {
    let text = std::fs::read_to_string(PLANAR_ARM).unwrap();
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
    let mut spec: ModelSpec = options.from_str(&text).unwrap();
    let mut rng = Rng(seed);
    let mut muscles = Vec::new();
    for m in &spec.muscles {
        for c in 0..copies {
            let mut copy = m.clone();
            copy.name = format!("{}_{c}", m.name);
            let points = match &mut copy.path {
                PathSpec::ViaPoints { points }
                | PathSpec::Wrapped { points, .. }
                | PathSpec::GeometryPath { points, .. } => points,
                PathSpec::ConstantMomentArms { .. } => unreachable!("the planar arm has paths in bodies"),
            };
            for p in points.iter_mut() {
                for x in p.position.iter_mut() {
                    *x += rng.range(-jitter, jitter);
                }
            }
            #[allow(irrefutable_let_patterns)]
            if let DynamicsSpec::WintersStark(ws) = &mut copy.dynamics {
                ws.fmax = Positive(ws.fmax.0 / copies as f64);
            }
            muscles.push(copy);
        }
    }
    spec.muscles = muscles;
    spec.name = format!("planar_arm_x{copies}");
    spec
}

/// The slow motion of the issue: 10 s of 0.5 Hz flexion-extension of both joints at 100 Hz.
pub fn slow_flexion_extension(model: &Model) -> Motion {
    Motion::sinusoid(model.dof_names(), &[0.6, 0.9], &[0.4, 0.5], 0.5, 0.01, 10.0).unwrap()
}

/// The fast motion of the issue: a minimum-jerk reach of both joints in 0.5 s, at 100 Hz.
pub fn fast_reach(model: &Model) -> Motion {
    Motion::minimum_jerk(model.dof_names(), &[0.2, 0.5], &[0.9, 1.4], 0.2, 0.5, 0.01, 0.9).unwrap()
}
