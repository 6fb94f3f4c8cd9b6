//! The conic form a criterion writes into: its structure is declared once per solve, its
//! numbers are overwritten at every sample, so nothing is allocated in the per-sample loop.
//!
//! The criterion of one sample is
//!
//! ```text
//! J(F) = sum_i (1/2 h_i F_i^2 + g_i F_i)                          quadratic and linear terms
//!      + sum_c c_c |a_c + b_c F_i(c)|^p_c                          power terms (power cones)
//!      + sum_e c_e max_k (a_ek + b_ek F_i(e,k))                    maximum terms (epigraphs)
//! ```
//!
//! with h_i >= 0, c >= 0. Every term touches single muscle forces: load sharing turns a power
//! term into an epigraph variable t_c with (t_c, 1, a_c + b_c F_i) in clarabel's power cone
//! (t^(1/p) >= |a + b F|), and a maximum term into an epigraph variable t_e >= each piece.

/// One power term `cost |offset + slope F_muscle|^exponent` (the exponent is structure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerTerm {
    /// Index of the muscle whose force enters the term.
    pub muscle: usize,
    /// The exponent p > 1 (fixed for the solve; p = 1 and p = 2 belong in the linear and
    /// quadratic parts).
    pub exponent: f64,
    /// a: the value of the term's base at F = 0 (units of the criterion's variable).
    pub offset: f64,
    /// b: the base's change per newton (1/N times the variable's unit).
    pub slope: f64,
    /// c >= 0: the term's weight in the criterion.
    pub cost: f64,
}

/// One piece `offset + slope F_muscle` of a maximum term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Index of the muscle whose force enters the piece.
    pub muscle: usize,
    /// Value at F = 0.
    pub offset: f64,
    /// Change per newton (1/N times the piece's unit).
    pub slope: f64,
}

/// One maximum term `cost max_k piece_k(F)` (its pieces' muscles are structure).
#[derive(Debug, Clone, PartialEq)]
pub struct MaxTerm {
    /// The pieces, one linear constraint each.
    pub pieces: Vec<Piece>,
    /// c >= 0: the term's weight in the criterion.
    pub cost: f64,
}

/// The per-sample conic form of a criterion over `muscles` muscles.
#[derive(Debug, Clone, PartialEq)]
pub struct ConicForm {
    /// h_i (criterion units / N^2), dim muscles: the diagonal of the quadratic part.
    pub hessian: Vec<f64>,
    /// g_i (criterion units / N), dim muscles: the linear part.
    pub gradient: Vec<f64>,
    /// The power terms, in the order the criterion declared them.
    pub powers: Vec<PowerTerm>,
    /// The maximum terms, in the order the criterion declared them.
    pub maxima: Vec<MaxTerm>,
    /// Weight of a squared reserve torque per DOF (criterion units / (N m)^2), if the criterion
    /// sets it; else load sharing uses its own default.
    pub reserve_weights: Option<Vec<f64>>,
    next_power: usize,
    next_max: usize,
}

impl ConicForm {
    /// An empty form for `muscles` muscles: only zero quadratic terms.
    pub fn new(muscles: usize) -> Self {
        Self {
            hessian: vec![0.0; muscles],
            gradient: vec![0.0; muscles],
            powers: Vec::new(),
            maxima: Vec::new(),
            reserve_weights: None,
            next_power: 0,
            next_max: 0,
        }
    }

    /// Number of muscles.
    pub fn muscles(&self) -> usize {
        self.hessian.len()
    }

    /// True when the form has only quadratic and linear terms (a QP; the exact polish applies).
    pub fn is_quadratic(&self) -> bool {
        self.powers.is_empty() && self.maxima.is_empty()
    }

    /// Structure: declares a power term of `muscle` with `exponent` (> 1).
    pub fn declare_power(&mut self, muscle: usize, exponent: f64) {
        self.powers.push(PowerTerm {
            muscle,
            exponent,
            offset: 0.0,
            slope: 0.0,
            cost: 0.0,
        });
    }

    /// Structure: declares a maximum term over pieces of the muscles `muscles` (in order).
    pub fn declare_max(&mut self, muscles: impl IntoIterator<Item = usize>) {
        let pieces = muscles
            .into_iter()
            .map(|muscle| Piece {
                muscle,
                offset: 0.0,
                slope: 0.0,
            })
            .collect();
        self.maxima.push(MaxTerm { pieces, cost: 0.0 });
    }

    /// Numbers: zeroes every number and rewinds to the first declared term (start of a sample).
    pub fn begin_sample(&mut self) {
        self.hessian.iter_mut().for_each(|h| *h = 0.0);
        self.gradient.iter_mut().for_each(|g| *g = 0.0);
        for p in &mut self.powers {
            (p.offset, p.slope, p.cost) = (0.0, 0.0, 0.0);
        }
        for m in &mut self.maxima {
            m.cost = 0.0;
            for piece in &mut m.pieces {
                (piece.offset, piece.slope) = (0.0, 0.0);
            }
        }
        self.next_power = 0;
        self.next_max = 0;
    }

    /// Numbers: adds `1/2 h F_i^2 + g F_i`.
    pub fn add_quadratic(&mut self, muscle: usize, h: f64, g: f64) {
        self.hessian[muscle] += h;
        self.gradient[muscle] += g;
    }

    /// Numbers: adds `weight (offset + slope F_i)^2` (expanded; the constant is dropped).
    pub fn add_square(&mut self, muscle: usize, weight: f64, offset: f64, slope: f64) {
        self.add_quadratic(muscle, 2.0 * weight * slope * slope, 2.0 * weight * offset * slope);
    }

    /// Numbers: the next declared power term, to be given its offset, slope and cost.
    ///
    /// Panics when a criterion asks for more terms than it declared (a bug in that criterion).
    pub fn next_power(&mut self) -> &mut PowerTerm {
        let k = self.next_power;
        self.next_power += 1;
        self.powers
            .get_mut(k)
            .expect("a criterion filled more power terms than it declared")
    }

    /// Numbers: the next declared maximum term, to be given its pieces' numbers and cost.
    ///
    /// Panics when a criterion asks for more terms than it declared (a bug in that criterion).
    pub fn next_max(&mut self) -> &mut MaxTerm {
        let k = self.next_max;
        self.next_max += 1;
        self.maxima
            .get_mut(k)
            .expect("a criterion filled more maximum terms than it declared")
    }

    /// The criterion's value at `forces` (N), dim muscles (constants dropped by
    /// [`ConicForm::add_square`] are not included).
    pub fn value(&self, forces: &[f64]) -> f64 {
        let mut j = 0.0;
        for (i, &f) in forces.iter().enumerate() {
            j += 0.5 * self.hessian[i] * f * f + self.gradient[i] * f;
        }
        for p in &self.powers {
            j += p.cost * (p.offset + p.slope * forces[p.muscle]).abs().powf(p.exponent);
        }
        for m in &self.maxima {
            let top = m
                .pieces
                .iter()
                .map(|q| q.offset + q.slope * forces[q.muscle])
                .fold(f64::NEG_INFINITY, f64::max);
            if top.is_finite() {
                j += m.cost * top;
            }
        }
        j
    }
}
