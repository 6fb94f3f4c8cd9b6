//! The bar on a cushion: a one-DOF test model with a contact, shared by the inverse's and the
//! forward model's constraint tests.

/// The bar (2 kg, centre of mass 0.3 m out) horizontal at q = 0; the cushion's top at the bar's
/// point (0.8, 0, 0) with its normal straight up; the muscle from (0, 0, 0.3) above the hinge to
/// the bar's point (0.2, 0, 0); `tie` (RON, e.g. a ligament, or empty) after the contact.
pub fn bar_on_a_cushion(tie: &str) -> String {
    MODEL.replace("CONSTRAINTS", &format!("{CUSHION} {tie}"))
}

/// The same bar with only the constraint elements `elements` (RON, e.g. a ligament; no cushion).
pub fn bar_with(elements: &str) -> String {
    MODEL.replace("CONSTRAINTS", elements)
}

/// The same bar with no constraint element: the muscle alone holds it.
pub fn bar_alone() -> String {
    MODEL.replace("CONSTRAINTS", "")
}

const CUSHION: &str = r#"Contact(
    name: "cushion",
    point: (body: "bar", position: (0.8, 0.0, 0.0)),
    surface: (body: "ground", xyz: (0.8, 0.0, -0.1), radii: (0.3, 0.2, 0.1)),
),"#;

const MODEL: &str = r#"(
    name: "bar_on_a_cushion",
    skeleton: Tree(
        gravity: (0.0, 0.0, -9.81),
        bodies: [
            (name: "ground"),
            (name: "bar", mass: 2.0, com: (0.3, 0.0, 0.0), inertia: (0.001, 0.0, 0.0, 0.05, 0.0, 0.05)),
        ],
        joints: [(name: "hinge", parent: "ground", child: "bar", kind: Revolute(axis: (0.0, 1.0, 0.0)))],
    ),
    muscles: [
        (
            name: "lifter",
            path: ViaPoints(points: [(body: "ground", position: (0.0, 0.0, 0.3)), (body: "bar", position: (0.2, 0.0, 0.0))]),
            dynamics: WintersStark(
                fmax: 1000.0,
                force_velocity: Tangent(max_shortening_velocity: 1.0),
                series_elastic: Exponential(stretch_at_fmax: 0.02),
            ),
        ),
    ],
    constraints: [CONSTRAINTS],
)"#;
