//! A symmetric positive definite sparse system whose pattern is fixed once and whose values change
//! every solve (the refined mode's normal equations): the fill-reducing ordering and symbolic Cholesky
//! factorisation are computed once (`SpdPattern`, shared by every system on it), each solve only
//! refactors the values numerically (faer's supernodal or simplicial `LLᵀ`, chosen by faer from the
//! pattern), and a kept factor (`SpdFactor`) solves again without refactoring while its values hold.

use faer::dyn_stack::{MemBuffer, MemStack};
use std::sync::Arc;

use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpdError {
    /// The symbolic analysis or the workspace allocation failed (out of memory).
    #[error("sparse Cholesky: {0}")]
    Setup(String),
    /// The values do not form a positive definite matrix.
    #[error("sparse Cholesky: the matrix is not positive definite")]
    NotPositiveDefinite,
    /// The right-hand side does not have `n × k` entries.
    #[error("sparse Cholesky: the right-hand side has {got} entries, expected {expected}")]
    RhsSize {
        /// Entries given.
        got: usize,
        /// `n × k`.
        expected: usize,
    },
}

/// The pattern of the lower triangle (diagonal included) of an `n × n` SPD matrix in compressed
/// columns, with its fill-reducing ordering and symbolic factorisation: what depends only on where the
/// non-zeros are, built once and shared (`Arc`) by every system of that pattern.
pub struct SpdPattern {
    n: usize,
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
}

impl SpdPattern {
    /// The pattern with non-zeros at `entries` (`(row, col)` pairs, either order, duplicates allowed;
    /// the diagonal is always included).
    pub fn new(
        n: usize,
        entries: impl IntoIterator<Item = (usize, usize)>,
    ) -> Result<Self, SpdError> {
        let mut columns: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for (r, c) in entries {
            let (r, c) = (r.max(c), r.min(c));
            if r < n {
                columns[c].push(r);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for mut rows in columns {
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend(rows);
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| SpdError::Setup(format!("{e:?}")))?;
        Ok(Self {
            n,
            pattern,
            symbolic,
        })
    }

    /// The matrix size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Stored entries of the lower triangle.
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// Where entry `(row, col)` (either order) lives in a system's values, if it is in the pattern.
    pub fn slot(&self, row: usize, col: usize) -> Option<usize> {
        let (r, c) = (row.max(col), row.min(col));
        let col_ptr = self.pattern.col_ptr();
        let start = *col_ptr.get(c)?;
        let end = *col_ptr.get(c + 1)?;
        self.pattern.row_idx()[start..end]
            .binary_search(&r)
            .ok()
            .map(|k| start + k)
    }
}

/// A numeric Cholesky factor of some values on an `SpdPattern`, kept to solve with again while those
/// values hold (`SpdSystem::factor_copy`, `SpdSystem::solve_with`).
#[derive(Clone)]
pub struct SpdFactor(Vec<f64>);

/// An SPD system on a shared `SpdPattern`: its values, their numeric factor and the workspace.
pub struct SpdSystem {
    pattern: Arc<SpdPattern>,
    values: Vec<f64>,
    factor: Vec<f64>,
    /// Whether `factor` holds the factor of `values` as they were last factored.
    factored: bool,
    buffer: MemBuffer,
    rhs_columns: usize,
    /// The most columns `solve_with` solves in one pass over the factor.
    wide_columns: usize,
}

impl SpdSystem {
    /// The system with non-zeros at `entries` (as `SpdPattern::new`), solving for `rhs_columns`
    /// right-hand sides at once.
    pub fn new(
        n: usize,
        entries: impl IntoIterator<Item = (usize, usize)>,
        rhs_columns: usize,
    ) -> Result<Self, SpdError> {
        Self::with_pattern(
            Arc::new(SpdPattern::new(n, entries)?),
            rhs_columns,
            rhs_columns,
        )
    }

    /// A system on an analysed pattern (no symbolic work) whose `solve` takes `rhs_columns`
    /// right-hand sides and whose `solve_with` takes any number, up to `wide_columns` in one pass over
    /// the factor.
    pub fn with_pattern(
        pattern: Arc<SpdPattern>,
        rhs_columns: usize,
        wide_columns: usize,
    ) -> Result<Self, SpdError> {
        let symbolic = &pattern.symbolic;
        let rhs_columns = rhs_columns.max(1);
        let wide_columns = wide_columns.max(rhs_columns);
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(wide_columns, Par::Seq));
        let buffer = MemBuffer::try_new(scratch).map_err(|e| SpdError::Setup(format!("{e:?}")))?;
        Ok(Self {
            values: vec![0.0; pattern.nnz()],
            factor: vec![0.0; symbolic.len_val()],
            factored: false,
            pattern,
            buffer,
            rhs_columns,
            wide_columns,
        })
    }

    /// The matrix size.
    pub fn n(&self) -> usize {
        self.pattern.n
    }

    /// The shared pattern.
    pub fn pattern(&self) -> &Arc<SpdPattern> {
        &self.pattern
    }

    /// Where entry `(row, col)` (either order) lives in `values_mut`, if it is in the pattern.
    pub fn slot(&self, row: usize, col: usize) -> Option<usize> {
        self.pattern.slot(row, col)
    }

    /// The lower triangle's values, in pattern order; set them before `solve` (this drops the
    /// current factor).
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    /// Factors the current values and solves in place for `rhs` (`n × rhs_columns`, column-major).
    pub fn solve(&mut self, rhs: &mut [f64]) -> Result<(), SpdError> {
        let columns = self.rhs_columns;
        self.check_rhs(rhs, columns)?;
        self.factor()?;
        let Self {
            pattern,
            factor,
            buffer,
            ..
        } = self;
        solve_in_place(&pattern.symbolic, factor, buffer, rhs, columns);
        Ok(())
    }

    /// The numeric factor of the values last solved with (`None` before a successful `solve`).
    pub fn factor_copy(&self) -> Option<SpdFactor> {
        self.factored.then(|| SpdFactor(self.factor.clone()))
    }

    /// Solves in place with a factor kept from a system on the same pattern, for `rhs` of `n × k`
    /// entries, column-major (any `k ≥ 1`, solved `wide_columns` at a time). The system's own values
    /// and factor are not touched.
    pub fn solve_with(&mut self, factor: &SpdFactor, rhs: &mut [f64]) -> Result<(), SpdError> {
        let n = self.n();
        if factor.0.len() != self.factor.len() {
            return Err(SpdError::Setup(
                "the factor belongs to another pattern".into(),
            ));
        }
        if n == 0 || !rhs.len().is_multiple_of(n) || rhs.is_empty() {
            return Err(SpdError::RhsSize {
                got: rhs.len(),
                expected: n * self.rhs_columns,
            });
        }
        for chunk in rhs.chunks_mut(n * self.wide_columns) {
            let k = chunk.len() / n;
            solve_in_place(
                &self.pattern.symbolic,
                &factor.0,
                &mut self.buffer,
                chunk,
                k,
            );
        }
        Ok(())
    }

    fn factor(&mut self) -> Result<(), SpdError> {
        let matrix = SparseColMatRef::new(self.pattern.pattern.as_ref(), &self.values);
        self.factored = false;
        self.pattern
            .symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                matrix,
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .map_err(|_| SpdError::NotPositiveDefinite)?;
        self.factored = true;
        Ok(())
    }

    fn check_rhs(&self, rhs: &[f64], columns: usize) -> Result<(), SpdError> {
        let expected = self.n() * columns;
        if rhs.len() != expected {
            return Err(SpdError::RhsSize {
                got: rhs.len(),
                expected,
            });
        }
        Ok(())
    }
}

/// Solves `L Lᵀ x = rhs` in place for `columns` column-major right-hand sides.
fn solve_in_place(
    symbolic: &SymbolicCholesky<usize>,
    factor: &[f64],
    buffer: &mut MemBuffer,
    rhs: &mut [f64],
    columns: usize,
) {
    let n = symbolic.nrows();
    let llt = LltRef::<'_, usize, f64>::new(symbolic, factor);
    let rhs = MatMut::from_column_major_slice_mut(rhs, n, columns);
    llt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(buffer));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_tridiagonal_system_for_two_right_hand_sides_and_refactors_new_values() {
        // The 1D Laplacian plus identity: [3 -1 0; -1 3 -1; 0 -1 3].
        let n = 3;
        let mut system = SpdSystem::new(n, [(0, 1), (2, 1), (1, 0)], 2).unwrap();
        let set = |s: &mut SpdSystem, d: f64| {
            for i in 0..n {
                let k = s.slot(i, i).unwrap();
                s.values_mut()[k] = d;
            }
            for i in 0..n - 1 {
                let k = s.slot(i + 1, i).unwrap();
                s.values_mut()[k] = -1.0;
            }
        };
        set(&mut system, 3.0);
        let x = [1.0, 2.0, 3.0, -1.0, 0.0, 1.0];
        let mut rhs = [
            3.0 * x[0] - x[1],
            -x[0] + 3.0 * x[1] - x[2],
            -x[1] + 3.0 * x[2],
            3.0 * x[3] - x[4],
            -x[3] + 3.0 * x[4] - x[5],
            -x[4] + 3.0 * x[5],
        ];
        system.solve(&mut rhs).unwrap();
        for (a, b) in rhs.iter().zip(&x) {
            assert!((a - b).abs() < 1e-12, "{rhs:?}");
        }
        // Same pattern, new values: the identity returns the right-hand side.
        set(&mut system, 1.0);
        for i in 0..n - 1 {
            let k = system.slot(i + 1, i).unwrap();
            system.values_mut()[k] = 0.0;
        }
        let mut rhs = x;
        system.solve(&mut rhs).unwrap();
        assert_eq!(rhs, x);
        assert_eq!(system.slot(0, 2), None);
    }

    #[test]
    fn a_kept_factor_solves_again_after_the_values_changed_and_for_more_columns() {
        let n = 3;
        let mut system = SpdSystem::new(n, [(0, 1), (2, 1)], 1).unwrap();
        let set = |s: &mut SpdSystem, d: f64| {
            for i in 0..n {
                let k = s.slot(i, i).unwrap();
                s.values_mut()[k] = d;
            }
            for i in 0..n - 1 {
                let k = s.slot(i + 1, i).unwrap();
                s.values_mut()[k] = -1.0;
            }
        };
        set(&mut system, 3.0);
        assert!(system.factor_copy().is_none());
        let mut rhs = [2.0, 1.0, 2.0];
        system.solve(&mut rhs).unwrap();
        let kept = system.factor_copy().unwrap();
        // New values: the kept factor still solves the old matrix, for two columns at once.
        set(&mut system, 5.0);
        assert!(system.factor_copy().is_none());
        let mut two = [2.0, 1.0, 2.0, 4.0, 2.0, 4.0];
        system.solve_with(&kept, &mut two).unwrap();
        for (a, b) in two.iter().zip([1.0, 1.0, 1.0, 2.0, 2.0, 2.0]) {
            assert!((a - b).abs() < 1e-12, "{two:?}");
        }
        assert!(system.solve_with(&kept, &mut [1.0, 2.0]).is_err());
        let other = SpdSystem::new(2, [(0, 1)], 1).unwrap();
        let mut other = other;
        assert!(other.solve_with(&kept, &mut [1.0, 2.0]).is_err());
    }

    #[test]
    fn an_indefinite_matrix_and_a_wrong_right_hand_side_are_errors_not_panics() {
        let mut system = SpdSystem::new(2, [(0, 1)], 1).unwrap();
        let (a, b, c) = (
            system.slot(0, 0).unwrap(),
            system.slot(1, 0).unwrap(),
            system.slot(1, 1).unwrap(),
        );
        system.values_mut()[a] = 1.0;
        system.values_mut()[b] = 2.0;
        system.values_mut()[c] = 1.0;
        assert_eq!(
            system.solve(&mut [1.0, 1.0]),
            Err(SpdError::NotPositiveDefinite)
        );
        assert!(matches!(
            system.solve(&mut [1.0]),
            Err(SpdError::RhsSize { .. })
        ));
    }
}
