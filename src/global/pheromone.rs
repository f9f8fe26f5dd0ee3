//! The pheromone of the ant colony planners: one value `tau_ij` per directed
//! edge cell -> neighbour, stored flat (8 slots per cell, slot = index in
//! [`MOVES8`](crate::grid::MOVES8)), with Eq. 3's evaporation, Eq. 4's
//! per-path deposit and the IACO bounds `[tau_min, tau_max]`.

/// Directed edge index of the move `slot` (index in `MOVES8`) out of `cell`.
#[inline]
pub fn edge_index(cell: usize, slot: usize) -> usize {
    cell * 8 + slot
}

/// Pheromone on every directed edge of a grid, 8 slots per cell.
#[derive(Debug, Clone, PartialEq)]
pub struct PheromoneMatrix {
    tau: Vec<f64>,
}

impl PheromoneMatrix {
    /// A matrix for `cells` cells with every edge at `tau0`.
    pub fn uniform(cells: usize, tau0: f64) -> Self {
        PheromoneMatrix {
            tau: vec![tau0; cells * 8],
        }
    }

    /// Number of edge slots (8 per cell).
    pub fn len(&self) -> usize {
        self.tau.len()
    }

    /// True for a matrix without cells.
    pub fn is_empty(&self) -> bool {
        self.tau.is_empty()
    }

    /// Pheromone on edge `edge` (see [`edge_index`]).
    #[inline]
    pub fn get(&self, edge: usize) -> f64 {
        self.tau[edge]
    }

    /// Sets the pheromone on edge `edge`.
    #[inline]
    pub fn set(&mut self, edge: usize, value: f64) {
        self.tau[edge] = value;
    }

    /// Eq. 3, first term: `tau <- (1 - rho) tau` on every edge.
    pub fn evaporate(&mut self, rho: f64) {
        let keep = 1.0 - rho;
        for t in &mut self.tau {
            *t *= keep;
        }
    }

    /// Eq. 3-4, deposit term: adds `amount` to every edge of a path (given as
    /// its edge indices). `amount` may be negative (Eq. 6's negative feedback).
    pub fn deposit(&mut self, edges: &[u32], amount: f64) {
        for &e in edges {
            self.tau[e as usize] += amount;
        }
    }

    /// Clamps every value into `[tau_min, tau_max]`; NaN becomes `tau_min` and
    /// infinity `tau_max`, so the matrix stays finite and positive.
    pub fn clamp(&mut self, tau_min: f64, tau_max: f64) {
        for t in &mut self.tau {
            // f64::max returns the other operand for NaN: branch-free.
            *t = t.max(tau_min).min(tau_max);
        }
    }

    /// Smallest and largest values (for tests and diagnostics).
    pub fn min_max(&self) -> (f64, f64) {
        self.tau
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
                (lo.min(t), hi.max(t))
            })
    }

    /// All values, edge-indexed.
    pub fn values(&self) -> &[f64] {
        &self.tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaporate_deposit_clamp() {
        let mut m = PheromoneMatrix::uniform(2, 1.0);
        assert_eq!(m.len(), 16);
        m.evaporate(0.25);
        assert!((m.get(3) - 0.75).abs() < 1e-15);
        m.deposit(&[3, 9], 0.5);
        assert!((m.get(3) - 1.25).abs() < 1e-15);
        assert!((m.get(9) - 1.25).abs() < 1e-15);
        m.deposit(&[3], -10.0);
        m.set(4, f64::NAN);
        m.set(5, f64::INFINITY);
        m.clamp(0.01, 1.0);
        assert_eq!(m.get(5), 1.0);
        assert_eq!(m.get(3), 0.01);
        assert_eq!(m.get(4), 0.01);
        assert_eq!(m.get(9), 1.0);
        assert_eq!(m.min_max(), (0.01, 1.0));
        assert_eq!(edge_index(2, 5), 21);
    }

    #[test]
    fn values_and_emptiness_follow_the_edges() {
        let empty = PheromoneMatrix::uniform(0, 1.0);
        assert!(empty.is_empty());
        assert!(empty.values().is_empty());
        let mut m = PheromoneMatrix::uniform(1, 0.5);
        assert!(!m.is_empty());
        m.deposit(&[2], 0.25);
        let v = m.values();
        assert_eq!(v.len(), 8);
        assert_eq!(v[2], 0.75);
        assert_eq!(v.iter().filter(|&&t| t == 0.5).count(), 7);
    }
}
