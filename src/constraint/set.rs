//! The elements of a model together: their layout in the programme (fixed once) and the
//! per-sample fill that writes every number into preallocated buffers.

use nalgebra::Vector3;

use super::{ActionKind, ActionSample, ConeSample, ConstraintElement};
use crate::geometry::{pull_on, PolylinePoint};
use crate::skeleton::SkeletonData;
use crate::{Error, Result};

/// The structure the elements add to the programme: unknowns with their DOF spans and bound
/// kinds, and cones with their dimensions. Fixed for a solve; load sharing sizes its programme
/// from it ([`crate::load_sharing::LoadSharing::with_constraints`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintLayout {
    /// Number of muscles (the first variables).
    pub muscles: usize,
    /// Number of DOFs (rows of the equations of motion).
    pub dofs: usize,
    /// Per unknown: the DOFs of its generalised-force column (ascending).
    pub spans: Vec<Vec<usize>>,
    /// Per unknown: whether it has a lower bound.
    pub has_lower: Vec<bool>,
    /// Per unknown: whether it has an upper bound.
    pub has_upper: Vec<bool>,
    /// Dimension of each cone.
    pub cone_dims: Vec<usize>,
}

impl ConstraintLayout {
    /// No elements: the plain load-sharing programme.
    pub fn empty(muscles: usize, dofs: usize) -> Self {
        Self {
            muscles,
            dofs,
            spans: Vec::new(),
            has_lower: Vec::new(),
            has_upper: Vec::new(),
            cone_dims: Vec::new(),
        }
    }

    /// Number of unknowns (lambda).
    pub fn unknowns(&self) -> usize {
        self.spans.len()
    }

    /// Number of variables of the cones' maps: muscles + unknowns.
    pub fn variables(&self) -> usize {
        self.muscles + self.unknowns()
    }

    /// Buffers for one sample's numbers, sized for this layout, with `actions` action entries.
    pub fn new_sample(&self, actions: usize) -> SampleConstraints {
        let u = self.unknowns();
        let nv = self.variables();
        SampleConstraints {
            actions: vec![ActionSample::default(); actions],
            lower: vec![0.0; u],
            upper: vec![f64::INFINITY; u],
            hessian: vec![0.0; u],
            gradient: vec![0.0; u],
            columns: vec![0.0; self.spans.iter().map(Vec::len).sum()],
            known: vec![0.0; self.dofs],
            cones: self
                .cone_dims
                .iter()
                .map(|&dim| ConeSample {
                    dim,
                    matrix: vec![0.0; dim * nv],
                    offset: vec![0.0; dim],
                })
                .collect(),
        }
    }
}

/// One sample's numbers of every element (allocated once by [`ConstraintSet::new_sample`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SampleConstraints {
    /// Every action of every element, in element order.
    pub actions: Vec<ActionSample>,
    /// Per unknown: lower bound (N), -inf where it has none.
    pub lower: Vec<f64>,
    /// Per unknown: upper bound (N), +inf where it has none.
    pub upper: Vec<f64>,
    /// Per unknown: h of its cost `1/2 h lambda^2 + g lambda` (criterion units / N^2).
    pub hessian: Vec<f64>,
    /// Per unknown: g of its cost (criterion units / N).
    pub gradient: Vec<f64>,
    /// The generalised-force columns C (N m or N per N), unknown by unknown, over each
    /// unknown's spanned DOFs in [`ConstraintLayout::spans`] order.
    pub columns: Vec<f64>,
    /// The known actions' generalised force (N m or N), dim DOFs: the programme's right-hand
    /// side is `T - known`.
    pub known: Vec<f64>,
    /// The cones, in element order.
    pub cones: Vec<ConeSample>,
}

/// What an element's cones may read at a sample: the pose, RNEA's transmitted forces, the
/// muscles' polylines and every action's numbers.
#[derive(Debug, Clone, Copy)]
pub struct ConeContext<'a> {
    data: &'a SkeletonData,
    polylines: &'a [Vec<PolylinePoint>],
    actions: &'a [ActionSample],
    bodies: &'a [[usize; 2]],
    kinds: &'a [ActionKind],
    action_of_unknown: &'a [usize],
    muscles: usize,
}

impl ConeContext<'_> {
    /// The pose of the sample (body poses, DOF twists, RNEA's forces).
    pub fn data(&self) -> &SkeletonData {
        self.data
    }

    /// Number of variables: muscles, then unknowns.
    pub fn variables(&self) -> usize {
        self.muscles + self.action_of_unknown.len()
    }

    /// Number of muscles (the first variables).
    pub fn muscles(&self) -> usize {
        self.muscles
    }

    /// The force (N per N of the variable, world) with which variable `j` (a muscle's tension,
    /// then the unknowns) pulls on the bodies for which `selected` is true.
    pub fn variable_pull(&self, j: usize, selected: &dyn Fn(usize) -> bool) -> Vector3<f64> {
        if j < self.muscles {
            return self
                .polylines
                .get(j)
                .map_or(Vector3::zeros(), |p| pull_on(p, selected).0);
        }
        self.action_pull(self.action_of_unknown[j - self.muscles], selected)
    }

    /// The force (N, world) of the known actions on the bodies for which `selected` is true.
    pub fn known_pull(&self, selected: &dyn Fn(usize) -> bool) -> Vector3<f64> {
        let mut f = Vector3::zeros();
        for (a, kind) in self.kinds.iter().enumerate() {
            if *kind == ActionKind::Known {
                f += self.actions[a].value * self.action_pull(a, selected);
            }
        }
        f
    }

    fn action_pull(&self, a: usize, selected: &dyn Fn(usize) -> bool) -> Vector3<f64> {
        let [b0, b1] = self.bodies[a];
        let d = self.actions[a].direction;
        let mut f = Vector3::zeros();
        if selected(b0) {
            f += d;
        }
        if selected(b1) {
            f -= d;
        }
        f
    }
}

/// The elements of a model with their layout: built once per solve, filled per sample.
#[derive(Debug)]
pub struct ConstraintSet<'a> {
    elements: &'a [Box<dyn ConstraintElement>],
    layout: ConstraintLayout,
    /// Per element: first action and first cone (dim elements + 1).
    action_start: Vec<usize>,
    cone_start: Vec<usize>,
    bodies: Vec<[usize; 2]>,
    kinds: Vec<ActionKind>,
    /// Per action: its unknown index, if it is one.
    unknown_of: Vec<Option<usize>>,
    action_of_unknown: Vec<usize>,
}

impl<'a> ConstraintSet<'a> {
    /// The layout of `elements` for a model with `muscles` muscles and `dofs` DOFs.
    pub fn new(elements: &'a [Box<dyn ConstraintElement>], muscles: usize, dofs: usize) -> Result<Self> {
        let mut layout = ConstraintLayout::empty(muscles, dofs);
        let (mut action_start, mut cone_start) = (vec![0], vec![0]);
        let (mut bodies, mut kinds, mut unknown_of, mut action_of_unknown) = (vec![], vec![], vec![], vec![]);
        for e in elements {
            for decl in e.actions() {
                if let Some(k) = decl.spanned_dofs().find(|&k| k >= dofs) {
                    return Err(Error::invalid(format!(
                        "constraint `{}`: action `{}` spans DOF {k}, the model has {dofs}",
                        e.name(),
                        decl.name
                    )));
                }
                bodies.push(decl.bodies);
                kinds.push(decl.kind);
                match decl.kind {
                    ActionKind::Unknown { lower, upper } => {
                        unknown_of.push(Some(layout.spans.len()));
                        action_of_unknown.push(bodies.len() - 1);
                        layout.spans.push(decl.spanned_dofs().collect());
                        layout.has_lower.push(lower);
                        layout.has_upper.push(upper);
                    }
                    ActionKind::Known => unknown_of.push(None),
                }
            }
            if let Some(&d) = e.cones().iter().find(|&&d| d < 2) {
                return Err(Error::invalid(format!(
                    "constraint `{}`: a second-order cone needs dimension >= 2, got {d}",
                    e.name()
                )));
            }
            layout.cone_dims.extend_from_slice(e.cones());
            action_start.push(bodies.len());
            cone_start.push(layout.cone_dims.len());
        }
        Ok(Self {
            elements,
            layout,
            action_start,
            cone_start,
            bodies,
            kinds,
            unknown_of,
            action_of_unknown,
        })
    }

    /// The structure the elements add to the programme.
    pub fn layout(&self) -> &ConstraintLayout {
        &self.layout
    }

    /// Number of unknowns (lambda), the length of the `unknowns` output of load sharing.
    pub fn unknowns(&self) -> usize {
        self.layout.unknowns()
    }

    /// Names of the unknowns, `element.action`, in programme order.
    pub fn unknown_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.unknowns());
        for e in self.elements {
            for decl in e.actions() {
                if decl.kind != ActionKind::Known {
                    names.push(format!("{}.{}", e.name(), decl.name));
                }
            }
        }
        names
    }

    /// Names of the cones, `element` (with `#k` after the first when an element has several),
    /// in programme order.
    pub fn cone_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.layout.cone_dims.len());
        for e in self.elements {
            for k in 0..e.cones().len() {
                names.push(if k == 0 {
                    e.name().to_string()
                } else {
                    format!("{}#{k}", e.name())
                });
            }
        }
        names
    }

    /// Buffers for one sample, to be reused at every sample.
    pub fn new_sample(&self) -> SampleConstraints {
        self.layout.new_sample(self.bodies.len())
    }

    /// Writes the numbers of every element at one sample into `sample` (no allocation).
    ///
    /// - `data`: the skeleton's memory after inverse dynamics (RNEA) at this sample's q, q', q''
    ///   (body poses, DOF twists, transmitted forces); a kinematic tree is needed for cones
    ///   on joint reactions.
    /// - `polylines`: each muscle's path at this pose ([`crate::geometry::MusclePath::polyline`]),
    ///   dim muscles; may be empty when no element has a cone.
    ///
    /// Errors when the sizes do not fit the layout.
    pub fn fill_sample(
        &self,
        data: &SkeletonData,
        polylines: &[Vec<PolylinePoint>],
        sample: &mut SampleConstraints,
    ) -> Result<()> {
        let layout = &self.layout;
        if sample.actions.len() != self.bodies.len()
            || sample.lower.len() != layout.unknowns()
            || sample.known.len() != layout.dofs
            || sample.cones.len() != layout.cone_dims.len()
        {
            return Err(Error::invalid("constraints: the sample buffers do not fit this set"));
        }
        if !layout.cone_dims.is_empty() && polylines.len() != layout.muscles {
            return Err(Error::invalid(format!(
                "constraints: cones need one polyline per muscle ({}), got {}",
                layout.muscles,
                polylines.len()
            )));
        }
        if data.dof_motions.len() != layout.dofs {
            return Err(Error::invalid(
                "constraints: the skeleton data has another number of DOFs",
            ));
        }
        for (e, element) in self.elements.iter().enumerate() {
            let range = self.action_start[e]..self.action_start[e + 1];
            element.fill_actions(data, &mut sample.actions[range]);
        }
        sample.known.iter_mut().for_each(|t| *t = 0.0);
        let mut column = 0;
        let mut a = 0;
        for element in self.elements {
            for decl in element.actions() {
                let s = &sample.actions[a];
                match self.unknown_of[a] {
                    Some(u) => {
                        sample.lower[u] = if layout.has_lower[u] {
                            s.lower
                        } else {
                            f64::NEG_INFINITY
                        };
                        sample.upper[u] = if layout.has_upper[u] { s.upper } else { f64::INFINITY };
                        sample.hessian[u] = s.hessian;
                        sample.gradient[u] = s.gradient;
                        for tau in decl.generalised_forces(s, data) {
                            sample.columns[column] = tau;
                            column += 1;
                        }
                    }
                    None => {
                        for (k, tau) in decl.spanned_dofs().zip(decl.generalised_forces(s, data)) {
                            sample.known[k] += s.value * tau;
                        }
                    }
                }
                a += 1;
            }
        }
        let context = ConeContext {
            data,
            polylines,
            actions: &sample.actions,
            bodies: &self.bodies,
            kinds: &self.kinds,
            action_of_unknown: &self.action_of_unknown,
            muscles: layout.muscles,
        };
        for (e, element) in self.elements.iter().enumerate() {
            let range = self.cone_start[e]..self.cone_start[e + 1];
            if !range.is_empty() {
                element.fill_cones(&context, &mut sample.cones[range]);
            }
        }
        Ok(())
    }
}
