//! The clarabel adapter for the SQP's subproblems (module docs of [`crate::sqp`]):
//! `min ½ yᵀ P y + qᵀ y` s.t. `A_eq y = b_eq` (the linearised (A.8), a zero cone) and, only when
//! the equality-constrained solution leaves it, the box `|y| ≤ radius` (a non-negative cone).
//! Both forms have the same sparsity for every frame, so each clarabel solver is set up once and
//! its data updated in place (`update_P/A/q/b`; presolve and zero-dropping off).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};

use super::problem::{Constraints, Jac, Mat18, NC, NX, PAIRS, Vec18};
use super::profile::{SqpProfile, Stopwatch};
use super::report::{QpFailure, SqpError};

/// Rows of the boxed QP's constraint matrix: equalities, then the box `y ≤ Δ`, `−y ≤ Δ`.
const NA: usize = NC + 2 * NX;

/// The data of one subproblem, `min ½ yᵀ P y + qᵀ y` s.t. `A_eq y = b_eq`, `|y| ≤ radius`.
pub(super) struct Subproblem {
    /// `P`, symmetric positive definite (its upper triangle is read).
    pub(super) p: Mat18,
    /// `q`.
    pub(super) q: Vec18,
    /// `A_eq`, the linearised constraints (A.8).
    pub(super) a_eq: Jac,
    /// `b_eq`.
    pub(super) b_eq: Constraints,
    /// The box's half-width.
    pub(super) radius: f64,
}

/// One clarabel solver with a fixed sparsity pattern, set up on first use and then updated in
/// place (`update_P/A/q/b` keep the symbolic factorisation and the first equilibration).
struct Slot {
    solver: Option<DefaultSolver<f64>>,
    /// `(row, col)` of the structural entries of the QP constraint matrix, column-major.
    a_pattern: Vec<(usize, usize)>,
    /// Rows of the constraint matrix.
    rows: usize,
}

/// The two QP forms of a step and their clarabel solvers, reused across iterations and fits:
/// the equality-constrained step (zero cone only), and the same with the box trust region
/// (`NonnegativeConeT`), solved only when the first leaves the box.
pub(super) struct Qp {
    equality: Slot,
    boxed: Slot,
    settings: DefaultSettings<f64>,
    /// clarabel iterations since the counter was last reset.
    pub(super) iterations: u32,
}

impl Qp {
    /// The adapter, no solver set up yet; `max_iter` is clarabel's iteration limit.
    pub(super) fn new(max_iter: u32) -> Self {
        // structural pattern of A = [∂c/∂x; I; −I]: R_k enters the rows of pairs containing k
        let mut a_pattern = Vec::new();
        for col in 0..NX {
            let (k, is_s) = (col / 6, col % 6 >= 3);
            for (row, &(p, q)) in PAIRS.iter().enumerate() {
                if (p == k || q == k) && !is_s {
                    a_pattern.push((row, col));
                }
            }
            for (row, &(p, q)) in PAIRS.iter().enumerate() {
                if p == k || q == k {
                    a_pattern.push((6 + row, col));
                }
            }
            a_pattern.push((NC + col, col));
            a_pattern.push((NC + NX + col, col));
        }
        let settings = DefaultSettings {
            verbose: false,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_iter,
            ..DefaultSettings::default()
        };
        Self {
            equality: Slot {
                solver: None,
                a_pattern: a_pattern.iter().copied().filter(|e| e.0 < NC).collect(),
                rows: NC,
            },
            boxed: Slot {
                solver: None,
                a_pattern,
                rows: NA,
            },
            settings,
            iterations: 0,
        }
    }

    /// Whether a clarabel solver has been set up.
    pub(super) fn is_set_up(&self) -> bool {
        self.equality.solver.is_some() || self.boxed.solver.is_some()
    }

    /// Forgets both solvers, so the next solves set up afresh (new equilibration).
    pub(super) fn reset(&mut self) {
        self.equality.solver = None;
        self.boxed.solver = None;
    }

    /// Solves the subproblem: first without the box (the solution is the boxed one when it lies
    /// inside), then with it if needed. The time in clarabel goes to `profile` when given.
    pub(super) fn solve(
        &mut self,
        data: &Subproblem,
        mut profile: Option<&mut SqpProfile>,
    ) -> Result<Result<Vec18, QpFailure>, SqpError> {
        match self.solve_in(false, data, profile.as_deref_mut())? {
            Ok(y) if y.amax() > data.radius => self.solve_in(true, data, profile),
            solved => Ok(solved),
        }
    }

    fn solve_in(
        &mut self,
        boxed: bool,
        data: &Subproblem,
        mut profile: Option<&mut SqpProfile>,
    ) -> Result<Result<Vec18, QpFailure>, SqpError> {
        let Subproblem {
            p,
            q,
            a_eq,
            b_eq,
            radius,
        } = data;
        let slot = if boxed {
            &mut self.boxed
        } else {
            &mut self.equality
        };
        let p_values: Vec<f64> = (0..NX)
            .flat_map(|j| (0..=j).map(move |i| (i, j)))
            .map(|(i, j)| p[(i, j)])
            .collect();
        let a_value = |row: usize, col: usize| {
            if row < NC {
                a_eq[(row, col)]
            } else if row < NC + NX {
                1.0
            } else {
                -1.0
            }
        };
        let a_values: Vec<f64> = slot.a_pattern.iter().map(|&(r, c)| a_value(r, c)).collect();
        let mut b = vec![*radius; slot.rows];
        b[..NC].copy_from_slice(b_eq.as_slice());
        let q = q.as_slice().to_vec();
        let clock = Stopwatch::start(profile.is_some());
        match &mut slot.solver {
            Some(solver) => {
                solver.update_P(&p_values).map_err(|_| SqpError::Setup)?;
                solver.update_A(&a_values).map_err(|_| SqpError::Setup)?;
                solver.update_q(&q).map_err(|_| SqpError::Setup)?;
                solver.update_b(&b).map_err(|_| SqpError::Setup)?;
                clock.add_to(profile.as_deref_mut().map(|p| &mut p.qp_update));
            }
            None => {
                let mut colptr = vec![0];
                let mut rowval = Vec::with_capacity(p_values.len());
                for j in 0..NX {
                    rowval.extend(0..=j);
                    colptr.push(rowval.len());
                }
                let pm = CscMatrix::new(NX, NX, colptr, rowval, p_values);
                let mut colptr = vec![0];
                let mut rowval = Vec::with_capacity(slot.a_pattern.len());
                for col in 0..NX {
                    rowval.extend(slot.a_pattern.iter().filter(|e| e.1 == col).map(|e| e.0));
                    colptr.push(rowval.len());
                }
                let am = CscMatrix::new(slot.rows, NX, colptr, rowval, a_values);
                let cones = if boxed {
                    vec![ZeroConeT(NC), NonnegativeConeT(2 * NX)]
                } else {
                    vec![ZeroConeT(NC)]
                };
                let solver = DefaultSolver::new(&pm, &q, &am, &b, &cones, self.settings.clone())
                    .map_err(|_| SqpError::Setup)?;
                slot.solver = Some(solver);
                clock.add_to(profile.as_deref_mut().map(|p| &mut p.qp_setup));
            }
        }
        let solver = slot.solver.as_mut().ok_or(SqpError::Setup)?;
        let clock = Stopwatch::start(profile.is_some());
        solver.solve();
        clock.add_to(profile.map(|p| &mut p.qp_solve));
        let sol = &solver.solution;
        self.iterations += sol.iterations;
        Ok(match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                Ok(Vec18::from_column_slice(&sol.x))
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                Err(QpFailure::Infeasible)
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                Err(QpFailure::Unbounded)
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => Err(QpFailure::IterationLimit),
            _ => Err(QpFailure::Numerical),
        })
    }
}
