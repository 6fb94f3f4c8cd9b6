//! The RON form of OpenSim's Thelen 2003 and Schutte 1993 muscles: one struct per OpenSim class,
//! each field named after the class's property (serde renames keep OpenSim's spelling, e.g.
//! `FmaxTendonStrain`), with the class's own default for every property a file may omit.
//!
//! The defaults are those of OpenSim 4.6's constructors (`constructProperties` of
//! `Thelen2003Muscle`, `Thelen2003Muscle_Deprecated`, `Schutte1993Muscle_Deprecated`, and of
//! their bases `Muscle`: Fmax 1000 N, l_opt 0.1 m, l_s 0.2 m, alpha_opt 0, v_max 10 l_opt/s,
//! controls in [0, 1]). Note that `Thelen2003Muscle_Deprecated`'s defaults differ from
//! `Thelen2003Muscle`'s (e.g. FmaxTendonStrain 0.033 against 0.04, Af 0.3 against 0.25). How each
//! property enters the equations: docs/muscles.md.

use serde::{Deserialize, Serialize};

use super::checked::{NonNegative, Positive};
use crate::skeleton::FunctionSpec;

/// OpenSim's `Thelen2003Muscle` (Thelen 2003 with Millard's numerics): first-order activation
/// with activation-dependent time constants, a Gaussian active force-length curve, an
/// exponential passive curve, an exponential-linear tendon, the force-velocity curve of
/// Thelen's eqs. 6-7 continued linearly, and fixed-width pennation.
///
/// RON: `Thelen2003(max_isometric_force: 798.52, optimal_fiber_length: 0.134,
/// tendon_slack_length: 0.143, pennation_angle_at_optimal: 0.209, FmaxTendonStrain: 0.033)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ThelenSpec {
    /// Maximum isometric force of the fibres, F_max (N); default 1000.
    #[serde(default = "default_max_isometric_force")]
    pub max_isometric_force: Positive,
    /// Optimal fibre length l_opt (m); default 0.1.
    #[serde(default = "default_optimal_fiber_length")]
    pub optimal_fiber_length: Positive,
    /// Tendon slack length l_s (m); default 0.2.
    #[serde(default = "default_tendon_slack_length")]
    pub tendon_slack_length: Positive,
    /// Pennation angle at the optimal fibre length alpha_opt (rad), in [0, pi/2); default 0.
    #[serde(default = "zero")]
    pub pennation_angle_at_optimal: NonNegative,
    /// Maximum contraction velocity v_max (optimal fibre lengths per second, l_opt/s);
    /// default 10.
    #[serde(default = "default_max_contraction_velocity")]
    pub max_contraction_velocity: Positive,
    /// Activation time constant tau_act (s); default 0.015.
    #[serde(default = "default_thelen_activation_time_constant")]
    pub activation_time_constant: Positive,
    /// Deactivation time constant tau_deact (s); default 0.050.
    #[serde(default = "default_thelen_deactivation_time_constant")]
    pub deactivation_time_constant: Positive,
    /// Tendon strain at F_max, e0_T (-); default 0.04.
    #[serde(rename = "FmaxTendonStrain", default = "default_thelen_fmax_tendon_strain")]
    pub fmax_tendon_strain: Positive,
    /// Passive fibre strain at F_max, e0_M (-); default 0.6.
    #[serde(rename = "FmaxMuscleStrain", default = "default_fmax_muscle_strain")]
    pub fmax_muscle_strain: Positive,
    /// Shape factor gamma of the Gaussian active force-length curve (-); default 0.45.
    #[serde(rename = "KshapeActive", default = "default_thelen_kshape_active")]
    pub kshape_active: Positive,
    /// Exponential shape factor k_PE of the passive force-length curve (-); default 5.
    #[serde(rename = "KshapePassive", default = "default_thelen_kshape_passive")]
    pub kshape_passive: Positive,
    /// Force-velocity shape factor A_f (-); default 0.25.
    #[serde(rename = "Af", default = "default_thelen_af")]
    pub af: Positive,
    /// Maximum normalised lengthening force F_len (-), > 1; default 1.4.
    #[serde(rename = "Flen", default = "default_thelen_flen")]
    pub flen: Positive,
    /// Fraction of F_len a F_len beyond which the force-velocity curve is continued linearly
    /// (-), > 1 / F_len; default 0.95.
    #[serde(default = "default_fv_linear_extrap_threshold")]
    pub fv_linear_extrap_threshold: Positive,
    /// Largest pennation angle (rad), in [0, pi/2]: it sets the shortest fibre length
    /// l_opt sin(alpha_opt) / sin(alpha_max); default acos(0.1) (84.26 deg).
    #[serde(default = "default_maximum_pennation_angle")]
    pub maximum_pennation_angle: NonNegative,
    /// Lowest activation a_min (-), at least 0.01 (OpenSim refuses less); default 0.01.
    #[serde(default = "default_minimum_activation")]
    pub minimum_activation: NonNegative,
    /// Lowest control, the lower bound of the activation in static optimisation (-), at least
    /// `minimum_activation`; default `minimum_activation` (as OpenSim sets it).
    #[serde(default)]
    pub min_control: Option<NonNegative>,
    /// Highest control, the upper bound of the activation in static optimisation (-), in
    /// (min_control, 1]; default 1.
    #[serde(default = "one")]
    pub max_control: Positive,
}

/// OpenSim's `Thelen2003Muscle_Deprecated` (the pre-4.0 Thelen muscle, derived from
/// `ActivationFiberLengthMuscle_Deprecated`): constant activation time constants, an
/// activation-scaled maximum velocity, a passive damping term, a tendon and a passive curve
/// that never go fully slack. Its defaults are its own, not `Thelen2003Muscle`'s.
///
/// RON: `Thelen2003Deprecated(max_isometric_force: 798.52, optimal_fiber_length: 0.134,
/// tendon_slack_length: 0.143, pennation_angle_at_optimal: 0.209)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ThelenDeprecatedSpec {
    /// Maximum isometric force of the fibres, F_max (N); default 1000.
    #[serde(default = "default_max_isometric_force")]
    pub max_isometric_force: Positive,
    /// Optimal fibre length l_opt (m); default 0.1.
    #[serde(default = "default_optimal_fiber_length")]
    pub optimal_fiber_length: Positive,
    /// Tendon slack length l_s (m); default 0.2.
    #[serde(default = "default_tendon_slack_length")]
    pub tendon_slack_length: Positive,
    /// Pennation angle at the optimal fibre length alpha_opt (rad), in [0, pi/2); default 0.
    #[serde(default = "zero")]
    pub pennation_angle_at_optimal: NonNegative,
    /// `Muscle`'s maximum contraction velocity (l_opt/s); default 10. This class's own dynamics
    /// use `Vmax` and `Vmax0`; OpenSim's static optimisation uses this one (the generic
    /// force-velocity curve of its inextensible-tendon force).
    #[serde(default = "default_max_contraction_velocity")]
    pub max_contraction_velocity: Positive,
    /// Activation time constant (s); default 0.01.
    #[serde(default = "default_deprecated_activation_time_constant")]
    pub activation_time_constant: Positive,
    /// Deactivation time constant (s); default 0.04.
    #[serde(default = "default_deprecated_deactivation_time_constant")]
    pub deactivation_time_constant: Positive,
    /// Maximum contraction velocity at full activation (l_opt/s); default 10.
    #[serde(rename = "Vmax", default = "default_vmax")]
    pub vmax: Positive,
    /// Maximum contraction velocity at zero activation (l_opt/s); default 5.
    #[serde(rename = "Vmax0", default = "default_vmax0")]
    pub vmax0: Positive,
    /// Tendon strain at F_max (-); default 0.033.
    #[serde(rename = "FmaxTendonStrain", default = "default_deprecated_fmax_tendon_strain")]
    pub fmax_tendon_strain: Positive,
    /// Passive fibre strain at F_max (-); default 0.6.
    #[serde(rename = "FmaxMuscleStrain", default = "default_fmax_muscle_strain")]
    pub fmax_muscle_strain: Positive,
    /// Shape factor of the Gaussian active force-length curve (-); default 0.5.
    #[serde(rename = "KshapeActive", default = "default_deprecated_kshape_active")]
    pub kshape_active: Positive,
    /// Exponential shape factor of the passive force-length curve (-); default 4.
    #[serde(rename = "KshapePassive", default = "default_deprecated_kshape_passive")]
    pub kshape_passive: Positive,
    /// Normalised passive damping in parallel with the contractile element (-); default 0.05.
    #[serde(default = "default_deprecated_damping")]
    pub damping: NonNegative,
    /// Force-velocity shape factor A_f (-); default 0.3.
    #[serde(rename = "Af", default = "default_deprecated_af")]
    pub af: Positive,
    /// Maximum normalised lengthening force F_len (-), > 1; default 1.8.
    #[serde(rename = "Flen", default = "default_deprecated_flen")]
    pub flen: Positive,
    /// Lowest control, the lower bound of the activation in static optimisation (-); default 0.
    #[serde(default = "zero")]
    pub min_control: NonNegative,
    /// Highest control, the upper bound of the activation in static optimisation (-), in
    /// (min_control, 1]; default 1.
    #[serde(default = "one")]
    pub max_control: Positive,
}

/// OpenSim's `Schutte1993Muscle_Deprecated` (the muscle of DAS3): activation whose rise rate
/// grows with the excitation, force-length curves as functions (SimmSpline in OpenSim's files),
/// Schutte's force-velocity relation with damping, fixed-width pennation; time normalised by
/// `time_scale`.
///
/// RON: `Schutte1993(max_isometric_force: 118, optimal_fiber_length: 0.1446,
/// tendon_slack_length: 0.003, activation1: 50.75286, activation2: 18.69159,
/// passive_force_length_curve: Some(SimmSpline(x: [-5, 0.998, ...], y: [0, 0, ...])))`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SchutteSpec {
    /// Maximum isometric force of the fibres, F_max (N); default 1000.
    #[serde(default = "default_max_isometric_force")]
    pub max_isometric_force: Positive,
    /// Optimal fibre length l_opt (m); default 0.1.
    #[serde(default = "default_optimal_fiber_length")]
    pub optimal_fiber_length: Positive,
    /// Tendon slack length l_s (m); default 0.2.
    #[serde(default = "default_tendon_slack_length")]
    pub tendon_slack_length: Positive,
    /// Pennation angle at the optimal fibre length alpha_opt (rad), in [0, pi/2); default 0.
    #[serde(default = "zero")]
    pub pennation_angle_at_optimal: NonNegative,
    /// `Muscle`'s maximum contraction velocity (l_opt/s); default 10. Schutte's own dynamics do
    /// not use it; OpenSim's static optimisation does (the generic force-velocity curve of its
    /// inextensible-tendon force).
    #[serde(default = "default_max_contraction_velocity")]
    pub max_contraction_velocity: Positive,
    /// The time unit of the normalised equations (s); default 0.1.
    #[serde(default = "default_time_scale")]
    pub time_scale: Positive,
    /// Activation rise parameter c1 (per normalised time unit): da/dt = (u - a)(c1 u + c2) while
    /// u >= a; default 7.667.
    #[serde(default = "default_activation1")]
    pub activation1: NonNegative,
    /// Activation parameter c2 (per normalised time unit), of rise and of decay
    /// (da/dt = (u - a) c2 while u < a); default 1.459854.
    #[serde(default = "default_activation2")]
    pub activation2: Positive,
    /// Normalised damping of the fibres (-): the passive force gains damping * l'_ce/(l_opt /
    /// time_scale); default 0.1.
    #[serde(default = "default_schutte_damping")]
    pub damping: Positive,
    /// Normalised tendon force against tendon strain (-, -); default OpenSim's 17-knot SimmSpline.
    #[serde(default = "default_tendon_force_length_curve")]
    pub tendon_force_length_curve: FunctionSpec,
    /// Normalised active fibre force against normalised fibre length (-, -); default OpenSim's
    /// 21-knot SimmSpline.
    #[serde(default = "default_active_force_length_curve")]
    pub active_force_length_curve: FunctionSpec,
    /// Normalised passive fibre force against normalised fibre length (-, -). When a file omits
    /// it, OpenSim uses not its default spline but the exponential exp(8 (l - 1)) / exp(4)
    /// (`calcNonzeroPassiveForce`): `None` is that exponential.
    #[serde(default)]
    pub passive_force_length_curve: Option<FunctionSpec>,
    /// Lowest control, the lower bound of the activation in static optimisation (-); default 0.
    #[serde(default = "zero")]
    pub min_control: NonNegative,
    /// Highest control, the upper bound of the activation in static optimisation (-), in
    /// (min_control, 1]; default 1.
    #[serde(default = "one")]
    pub max_control: Positive,
    /// The activation stages in front of the fibre: `OpenSim` (the default, not written by the
    /// importer) is Schutte's one activation state of `activation1`, `activation2` and
    /// `time_scale`; `Happee1994(...)` the paper's excitation and active state instead.
    #[serde(default, skip_serializing_if = "ActivationSpec::is_opensim")]
    pub activation: ActivationSpec,
}

/// The activation stages of an OpenSim muscle in a model file.
///
/// RON: `activation: Happee1994(excitation_time: 0.04, activation_time: 0.0144,
/// deactivation_time: 0.0535)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub enum ActivationSpec {
    /// The class's own activation dynamics, as OpenSim has them (one state at lag 1; the input
    /// two samples behind the force).
    #[default]
    OpenSim,
    /// The paper's excitation and active-state stages (Happee 1994, Table 1: two first-order
    /// systems in series, E at lag 2 and A at lag 1; the input three samples behind the force),
    /// A the fibre's activation.
    Happee1994(Happee1994ActivationSpec),
}

impl ActivationSpec {
    /// True for the class's own activation (the default).
    pub fn is_opensim(&self) -> bool {
        *self == Self::OpenSim
    }
}

/// The time constants of the paper's excitation and active-state stages (defaults: Happee
/// 1994, Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Happee1994ActivationSpec {
    /// Neural-excitation time constant T_ne (s), default 0.040.
    #[serde(default = "default_excitation_time")]
    pub excitation_time: Positive,
    /// Active-state rise time constant T_act (s), used while E > A; default 0.010.
    #[serde(default = "default_activation_time")]
    pub activation_time: Positive,
    /// Active-state decay time constant T_deact (s), used while E <= A; default 0.050.
    #[serde(default = "default_deactivation_time")]
    pub deactivation_time: Positive,
    /// The discrete analogue the inverse inverts: `paper` (the default, the paper's Table 1),
    /// `switching` (the E = A crossing located inside the active state's interval) or `path`
    /// (the fibre's activation along A's path over its interval instead of held).
    #[serde(default, skip_serializing_if = "is_paper")]
    pub discrete: crate::muscle::DiscreteAnalogue,
}

fn is_paper(discrete: &crate::muscle::DiscreteAnalogue) -> bool {
    *discrete == crate::muscle::DiscreteAnalogue::Paper
}

fn default_excitation_time() -> Positive {
    Positive(crate::muscle::ActivationDynamics::happee1994().excitation_time)
}
fn default_activation_time() -> Positive {
    Positive(crate::muscle::ActivationDynamics::happee1994().activation_time)
}
fn default_deactivation_time() -> Positive {
    Positive(crate::muscle::ActivationDynamics::happee1994().deactivation_time)
}

impl Default for ThelenSpec {
    fn default() -> Self {
        ron::from_str("()").expect("every field has a default")
    }
}

impl Default for ThelenDeprecatedSpec {
    fn default() -> Self {
        ron::from_str("()").expect("every field has a default")
    }
}

impl Default for SchutteSpec {
    fn default() -> Self {
        ron::from_str("()").expect("every field has a default")
    }
}

fn zero() -> NonNegative {
    NonNegative(0.0)
}
fn one() -> Positive {
    Positive(1.0)
}
fn default_max_isometric_force() -> Positive {
    Positive(1000.0)
}
fn default_optimal_fiber_length() -> Positive {
    Positive(0.1)
}
fn default_tendon_slack_length() -> Positive {
    Positive(0.2)
}
fn default_max_contraction_velocity() -> Positive {
    Positive(10.0)
}
fn default_fmax_muscle_strain() -> Positive {
    Positive(0.6)
}
fn default_thelen_activation_time_constant() -> Positive {
    Positive(0.015)
}
fn default_thelen_deactivation_time_constant() -> Positive {
    Positive(0.050)
}
fn default_thelen_fmax_tendon_strain() -> Positive {
    Positive(0.04)
}
fn default_thelen_kshape_active() -> Positive {
    Positive(0.45)
}
fn default_thelen_kshape_passive() -> Positive {
    Positive(5.0)
}
fn default_thelen_af() -> Positive {
    Positive(0.25)
}
fn default_thelen_flen() -> Positive {
    Positive(1.4)
}
fn default_fv_linear_extrap_threshold() -> Positive {
    Positive(0.95)
}
fn default_maximum_pennation_angle() -> NonNegative {
    NonNegative(0.1f64.acos())
}
fn default_minimum_activation() -> NonNegative {
    NonNegative(0.01)
}
fn default_deprecated_activation_time_constant() -> Positive {
    Positive(0.01)
}
fn default_deprecated_deactivation_time_constant() -> Positive {
    Positive(0.04)
}
fn default_vmax() -> Positive {
    Positive(10.0)
}
fn default_vmax0() -> Positive {
    Positive(5.0)
}
fn default_deprecated_fmax_tendon_strain() -> Positive {
    Positive(0.033)
}
fn default_deprecated_kshape_active() -> Positive {
    Positive(0.5)
}
fn default_deprecated_kshape_passive() -> Positive {
    Positive(4.0)
}
fn default_deprecated_damping() -> NonNegative {
    NonNegative(0.05)
}
fn default_deprecated_af() -> Positive {
    Positive(0.3)
}
fn default_deprecated_flen() -> Positive {
    Positive(1.8)
}
fn default_time_scale() -> Positive {
    Positive(0.1)
}
fn default_activation1() -> NonNegative {
    NonNegative(7.667)
}
fn default_activation2() -> Positive {
    Positive(1.459854)
}
fn default_schutte_damping() -> Positive {
    Positive(0.1)
}

/// OpenSim's default tendon force-strain SimmSpline of `Schutte1993Muscle_Deprecated`.
pub fn default_tendon_force_length_curve() -> FunctionSpec {
    FunctionSpec::SimmSpline {
        x: vec![
            -10.0, -0.002, -0.001, 0.0, 0.00131, 0.00281, 0.00431, 0.00581, 0.00731, 0.00881, 0.0103, 0.0118, 0.0123,
            9.2, 9.201, 9.202, 20.0,
        ],
        y: vec![
            0.0, 0.0, 0.0, 0.0, 0.0108, 0.0257, 0.0435, 0.0652, 0.0915, 0.123, 0.161, 0.208, 0.227, 345.0, 345.0,
            345.0, 345.0,
        ],
    }
}

/// OpenSim's default active force-length SimmSpline of `Schutte1993Muscle_Deprecated`.
pub fn default_active_force_length_curve() -> FunctionSpec {
    FunctionSpec::SimmSpline {
        x: vec![
            -5.307692, -4.307692, -1.923077, -0.884615, -0.269231, 0.230769, 0.461538, 0.52725, 0.62875, 0.71875,
            0.86125, 1.045, 1.2175, 1.43875, 1.5, 1.615385, 2.0, 2.961538, 3.692308, 5.461538, 9.901902,
        ],
        y: vec![
            0.012188, 0.021899, 0.036466, 0.052493, 0.075312, 0.114158, 0.157859, 0.226667, 0.636667, 0.856667, 0.95,
            0.993333, 0.77, 0.246667, 0.193821, 0.133252, 0.072683, 0.044417, 0.036341, 0.021899, 0.007332,
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse<T: serde::de::DeserializeOwned>(text: &str) -> T {
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .from_str(text)
            .unwrap()
    }

    #[test]
    fn omitted_properties_take_each_classs_own_opensim_default() {
        let t: ThelenSpec = parse("()");
        let d: ThelenDeprecatedSpec = parse("()");
        assert_eq!((t.fmax_tendon_strain.0, d.fmax_tendon_strain.0), (0.04, 0.033));
        assert_eq!((t.af.0, d.af.0), (0.25, 0.3));
        assert_eq!((t.flen.0, d.flen.0), (1.4, 1.8));
        assert_eq!((t.kshape_active.0, d.kshape_active.0), (0.45, 0.5));
        assert_eq!((t.kshape_passive.0, d.kshape_passive.0), (5.0, 4.0));
        assert_eq!(
            (t.activation_time_constant.0, d.activation_time_constant.0),
            (0.015, 0.01)
        );
        assert_eq!(t.min_control, None);
        let s: SchutteSpec = parse("()");
        assert_eq!((s.time_scale.0, s.activation1.0, s.damping.0), (0.1, 7.667, 0.1));
        assert!(s.passive_force_length_curve.is_none());
        assert_eq!(s, SchutteSpec::default());
    }

    #[test]
    fn opensim_spellings_are_the_field_names() {
        let t: ThelenSpec = parse("(FmaxTendonStrain: 0.033, KshapeActive: 0.5, Flen: 1.8, minimum_activation: 0.02)");
        assert_eq!((t.fmax_tendon_strain.0, t.kshape_active.0, t.flen.0), (0.033, 0.5, 1.8));
        let bad = ron::from_str::<ThelenSpec>("(fmax_tendon_strain: 0.033)");
        assert!(bad.is_err(), "the Rust name is not a field of the file");
        let s: SchutteSpec = parse("(passive_force_length_curve: Some(SimmSpline(x: [0.0, 1.0], y: [0.0, 1.0])))");
        assert!(matches!(
            s.passive_force_length_curve,
            Some(FunctionSpec::SimmSpline { .. })
        ));
    }
}
