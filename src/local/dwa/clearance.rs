//! Clearance of the inflated robot disc at the points of a rollout: a lower
//! bound on the known map's distance ([`MapProbe`], exact near contact) and
//! the nearest sensed obstacle at its predicted position ([`clearance_at`]).

use super::rollout::DwaScratch;
use crate::grid::Point;
use crate::grid::distance::DistanceField;

/// Known-map clearance for rollouts. The field's bilinear value can exceed
/// the true distance (by up to 0.354 cells near corners), which would let a
/// rollout graze a wall, so rollouts use a lower bound instead: the distance
/// is 1-Lipschitz, so `max_k (D(q_k) - |p - q_k|)` over the four lattice
/// points `q_k` around `p` (exact distances `D`) never exceeds it. Where that
/// bound says the disc may touch, the exact clearance decides.
pub(crate) struct MapProbe<'a> {
    field: &'a DistanceField,
    ox: f64,
    oy: f64,
    res: f64,
    /// `2 / res`: lattice units per metre.
    inv_half: f64,
    height: f64,
    lw: usize,
    lh: usize,
}

impl<'a> MapProbe<'a> {
    pub(crate) fn new(field: &'a DistanceField, grid: &crate::grid::Grid) -> Self {
        MapProbe {
            field,
            ox: grid.origin().x,
            oy: grid.origin().y,
            res: grid.resolution(),
            inv_half: 2.0 / grid.resolution(),
            height: grid.height() as f64,
            lw: 2 * grid.width() + 1,
            lh: 2 * grid.height() + 1,
        }
    }

    /// Clearance in metres minus `inflate`, never above the truth (or `cap`
    /// when it is surely beyond); exact when close to (or below) zero.
    /// Whatever `cap`, the value is that of the full rule (the best corner
    /// bound, exact near contact) where it is below `cap`, and at least `cap`
    /// where the full rule's is: callers take the smaller of it and `cap`.
    #[inline]
    pub(crate) fn clearance(&self, x: f64, y: f64, inflate: f64, cap: f64) -> f64 {
        let u = 2.0 * (x - self.ox) / self.res;
        let v = 2.0 * (self.height - (y - self.oy) / self.res);
        if !(u > 0.0 && v > 0.0 && u < (self.lw - 1) as f64 && v < (self.lh - 1) as f64) {
            return -inflate;
        }
        // u, v > 0 here: truncation is the floor (and needs no libm call).
        let (i0, j0) = (u as usize, v as usize);
        let (fu, fv) = (u - i0 as f64, v - j0 as f64);
        let sq = [
            self.field.lattice_squared(i0, j0).unwrap_or(0),
            self.field.lattice_squared(i0 + 1, j0).unwrap_or(0),
            self.field.lattice_squared(i0, j0 + 1).unwrap_or(0),
            self.field.lattice_squared(i0 + 1, j0 + 1).unwrap_or(0),
        ];
        // Lattice units are half cells. Every corner is within sqrt 2 lattice
        // units of `p`, so the smallest corner distance less sqrt 2 bounds the
        // truth from below: a quick exit far from the walls.
        let half = 0.5 * self.res;
        let least = sq[0].min(sq[1]).min(sq[2]).min(sq[3]);
        // The same exit without a square root first: `least` at or above
        // the square of the distance it needs (with a margin far above
        // rounding) implies the test below, which alone decides otherwise.
        let need = (cap + inflate) * self.inv_half + std::f64::consts::SQRT_2;
        if need <= 0.0 || f64::from(least) >= need * need * (1.0 + 1e-9) + 1e-9 {
            return cap;
        }
        if (root(least) - std::f64::consts::SQRT_2) * half - inflate >= cap {
            return cap;
        }
        let exact_below = 0.1 * self.res;
        let far = cap >= exact_below;
        let mut lower = f64::NEG_INFINITY;
        for (k, (di, dj)) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .into_iter()
            .enumerate()
        {
            let (du, dv) = (fu - di, fv - dj);
            let b = root(sq[k]) - (du * du + dv * dv).sqrt();
            // Rounding is monotone: one corner's bound at or above the cap
            // puts the best one there too (and, the cap being at least
            // 0.1 cells, above the exact branch below).
            if far && b * half - inflate >= cap {
                return cap;
            }
            if b > lower {
                lower = b;
            }
        }
        let c = lower * half - inflate;
        if c < exact_below {
            self.field.clearance_exact(Point::new(x, y)) - inflate
        } else {
            c
        }
    }
}

/// Squared lattice distances below this have their square roots in
/// [`ROOTS`].
const ROOT_TABLE: u32 = 4096;

/// `sqrt(i)` for `i < ROOT_TABLE`, computed once.
static ROOTS: std::sync::LazyLock<Vec<f64>> =
    std::sync::LazyLock::new(|| (0..ROOT_TABLE).map(|i| f64::from(i).sqrt()).collect());

/// `sqrt(sq)`, the same value as `f64::from(sq).sqrt()`, from [`ROOTS`] when
/// it is there.
#[inline]
fn root(sq: u32) -> f64 {
    if sq < ROOT_TABLE {
        ROOTS[sq as usize]
    } else {
        f64::from(sq).sqrt()
    }
}

/// Clearance of the inflated robot disc at `(x, y)` at rollout time `tau`:
/// the smaller of the map's and the nearest sensed obstacle's, or `cap` when
/// both are farther (values above the cap are never used). `map` is `None`
/// where the map is known to be farther than the cap.
#[inline]
pub(crate) fn clearance_at(
    map: Option<&MapProbe>,
    o: &DwaScratch,
    x: f64,
    y: f64,
    tau: f64,
    inflate: f64,
    cap: f64,
) -> f64 {
    let mut best = cap;
    let n = o.ox.len();
    if n > 0 && o.uniform {
        // The obstacles first, then the map with their clearance as its cap
        // (its quick exits fire sooner): `min` is exact and the map's value
        // is the full rule's below any cap of at least 0.1 cells.
        return with_map(map, nearest_uniform(o, x, y, tau), x, y, inflate, cap);
    }
    if let Some(map) = map {
        best = best.min(map.clearance(x, y, inflate, cap));
    }
    if n == 0 {
        return best;
    }
    for i in 0..n {
        // d - reach < best  <=>  d^2 < (best + reach)^2, when best + reach > 0.
        let t = best + o.reach[i];
        if t <= 0.0 {
            continue;
        }
        let dx = x - (o.ox[i] + o.vx[i] * tau);
        let dy = y - (o.oy[i] + o.vy[i] * tau);
        let d2 = dx * dx + dy * dy;
        if d2 < t * t {
            best = d2.sqrt() - o.reach[i];
        }
    }
    best
}

/// The clearance at `(x, y)` when the sensed obstacles, all of one radius,
/// give `obstacles` there: the smaller of it (or `cap`) and the map's, the
/// map probed with the obstacles' clearance as its cap.
#[inline]
pub(crate) fn with_map(
    map: Option<&MapProbe>,
    obstacles: f64,
    x: f64,
    y: f64,
    inflate: f64,
    cap: f64,
) -> f64 {
    let mut best = cap.min(obstacles);
    if let Some(map) = map {
        let limit = if best >= 0.1 * map.res { best } else { cap };
        best = best.min(map.clearance(x, y, inflate, limit));
    }
    best
}

/// The clearance of obstacles of radius-plus-inflation `reach` at `(x, y)`
/// from the smallest squared distance `d2` to their centres (infinite when
/// there is none), as [`nearest_uniform`] gives it.
#[inline]
pub(crate) fn uniform_clearance(d2: f64, reach: f64) -> f64 {
    d2.sqrt() - reach
}

/// The clearance of the nearest of the sensed obstacles of `o`, all of
/// one radius, at `(x, y)` at rollout time `tau`; four independent lanes
/// over exact chunks (no bounds checks, so the loop vectorises).
#[inline]
fn nearest_uniform(o: &DwaScratch, x: f64, y: f64, tau: f64) -> f64 {
    let mut m = [f64::INFINITY; 4];
    let ox = o.ox.chunks_exact(4);
    let oy = o.oy.chunks_exact(4);
    let vx = o.vx.chunks_exact(4);
    let vy = o.vy.chunks_exact(4);
    let tail = (
        ox.remainder(),
        oy.remainder(),
        vx.remainder(),
        vy.remainder(),
    );
    for (((ox, oy), vx), vy) in ox.zip(oy).zip(vx).zip(vy) {
        let (Ok(ox), Ok(oy), Ok(vx), Ok(vy)) = (
            <&[f64; 4]>::try_from(ox),
            <&[f64; 4]>::try_from(oy),
            <&[f64; 4]>::try_from(vx),
            <&[f64; 4]>::try_from(vy),
        ) else {
            continue;
        };
        for l in 0..4 {
            let dx = x - (ox[l] + vx[l] * tau);
            let dy = y - (oy[l] + vy[l] * tau);
            let d2 = dx * dx + dy * dy;
            m[l] = if d2 < m[l] { d2 } else { m[l] };
        }
    }
    for i in 0..tail.0.len() {
        let dx = x - (tail.0[i] + tail.2[i] * tau);
        let dy = y - (tail.1[i] + tail.3[i] * tau);
        let d2 = dx * dx + dy * dy;
        m[0] = if d2 < m[0] { d2 } else { m[0] };
    }
    let d2 = m[0].min(m[1]).min(m[2].min(m[3]));
    uniform_clearance(d2, o.reach[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    /// A moving obstacle is met where it will be at `tau`, not where it is.
    #[test]
    fn a_moving_obstacle_is_checked_at_its_predicted_position() {
        let mut o = DwaScratch::default();
        o.ox.push(5.0);
        o.oy.push(0.0);
        o.vx.push(1.0);
        o.vy.push(0.5);
        o.reach.push(0.5);
        o.uniform = false;
        // At tau = 2 s the obstacle is at (7, 1).
        let at = |x: f64, y: f64| clearance_at(None, &o, x, y, 2.0, 0.0, 10.0);
        assert!((at(7.0, 1.0) + 0.5).abs() < 1e-12);
        assert!((at(7.0, 4.0) - 2.5).abs() < 1e-12);
        // Where it is now is 2.24 m from where it will be.
        assert!(at(5.0, 0.0) > 1.7);
    }

    /// A 10 x 5 map with three small blocks, for the clearance probes.
    fn probe_grid() -> Grid {
        Grid::from_rows(&[
            "..........",
            "...##.....",
            "...#......",
            "......#...",
            "..........",
        ])
        .unwrap()
    }

    #[test]
    fn rollout_clearance_never_exceeds_the_truth() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let mut o = DwaScratch::default();
        for (x, y, r) in [(7.0, 1.0, 0.5), (2.0, 4.5, 0.2)] {
            o.ox.push(x);
            o.oy.push(y);
            o.vx.push(0.0);
            o.vy.push(0.0);
            o.reach.push(r + 0.3);
        }
        for uniform in [false, true] {
            o.uniform = uniform;
            if uniform {
                o.reach = vec![0.8, 0.8];
            }
            for i in 0..100 {
                for j in 0..50 {
                    let (x, y) = (0.05 + i as f64 * 0.1, 0.05 + j as f64 * 0.1);
                    let got = clearance_at(Some(&map), &o, x, y, 0.0, 0.3, 3.0);
                    let exact_map = field.clearance_exact(Point::new(x, y)) - 0.3;
                    let exact_obs = (0..2)
                        .map(|k| (x - o.ox[k]).hypot(y - o.oy[k]) - o.reach[k])
                        .fold(f64::INFINITY, f64::min);
                    let truth = exact_map.min(exact_obs).min(3.0);
                    assert!(got <= truth + 1e-9, "({x}, {y}): {got} > {truth}");
                    // Exact near contact, and never far below.
                    if truth < 0.1 {
                        assert!((got - truth).abs() < 1e-9, "({x}, {y}): {got} vs {truth}");
                    }
                    assert!(got >= truth - 0.75, "({x}, {y}): {got} vs {truth}");
                }
            }
        }
    }

    /// The map probe's quick exits (the squared test, the table of square
    /// roots, one corner's bound at the cap) give the value of the plain
    /// rule bit for bit, up to the cap: the bound from
    /// the nearest lattice corner, else the best corner bound, exact near
    /// contact.
    #[test]
    fn the_map_probe_shortcuts_change_no_value() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let plain = |x: f64, y: f64, inflate: f64, cap: f64| -> f64 {
            let u = 2.0 * (x - map.ox) / map.res;
            let v = 2.0 * (map.height - (y - map.oy) / map.res);
            let (i0, j0) = (u.floor() as usize, v.floor() as usize);
            let (fu, fv) = (u - i0 as f64, v - j0 as f64);
            let corners = [(0, 0), (1, 0), (0, 1), (1, 1)];
            let sq: Vec<f64> = corners
                .iter()
                .map(|&(di, dj)| f64::from(field.lattice_squared(i0 + di, j0 + dj).unwrap()))
                .collect();
            let half = 0.5 * map.res;
            let least = sq.iter().copied().fold(f64::INFINITY, f64::min);
            if (least.sqrt() - std::f64::consts::SQRT_2) * half - inflate >= cap {
                return cap;
            }
            let lower = corners
                .iter()
                .zip(&sq)
                .map(|(&(di, dj), s)| {
                    let (du, dv) = (fu - di as f64, fv - dj as f64);
                    s.sqrt() - (du * du + dv * dv).sqrt()
                })
                .fold(f64::NEG_INFINITY, f64::max);
            let c = lower * half - inflate;
            if c < 0.1 * map.res {
                field.clearance_exact(Point::new(x, y)) - inflate
            } else {
                c
            }
        };
        for cap in [0.05, 0.5, 1.0, 3.0] {
            for inflate in [0.0, 0.3, 0.8] {
                for i in 1..770 {
                    for j in 1..385 {
                        let (x, y) = (i as f64 * 0.013, j as f64 * 0.013);
                        let (got, want) =
                            (map.clearance(x, y, inflate, cap), plain(x, y, inflate, cap));
                        // Callers take the smaller of the value and the cap.
                        assert_eq!(
                            got.min(cap).to_bits(),
                            want.min(cap).to_bits(),
                            "({x}, {y}, {inflate}, {cap})"
                        );
                    }
                }
            }
        }
        for i in 0..ROOT_TABLE + 10 {
            assert_eq!(root(i).to_bits(), f64::from(i).sqrt().to_bits());
        }
    }

    /// With obstacles of one radius, the map is probed after them with
    /// their clearance as its cap: the same value, bit for bit, as the map
    /// first with the cycle's cap, then the obstacles.
    #[test]
    fn probing_the_map_after_the_obstacles_changes_no_value() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let mut o = DwaScratch::default();
        for (x, y, vx) in [(7.0, 1.0, 0.3), (2.0, 4.5, 0.0), (4.2, 2.2, -0.2)] {
            o.ox.push(x);
            o.oy.push(y);
            o.vx.push(vx);
            o.vy.push(0.1);
            o.reach.push(0.8);
        }
        o.uniform = true;
        for cap in [0.05_f64, 0.5, 1.0, 3.0] {
            for inflate in [0.0, 0.3, 0.8] {
                for tau in [0.0, 1.3] {
                    for i in 0..520 {
                        for j in 0..260 {
                            let (x, y) = (-0.1 + i as f64 * 0.0197, -0.1 + j as f64 * 0.0197);
                            let first = cap.min(map.clearance(x, y, inflate, cap));
                            let want = first.min(nearest_uniform(&o, x, y, tau));
                            let got = clearance_at(Some(&map), &o, x, y, tau, inflate, cap);
                            assert_eq!(got.to_bits(), want.to_bits(), "({x}, {y}, {cap})");
                        }
                    }
                }
            }
        }
    }

    /// On a map of 0.5 m cells the probe's lower bound is in metres: never
    /// above the exact clearance, exact near contact.
    #[test]
    fn the_map_probe_is_in_metres_on_half_metre_cells() {
        let g = probe_grid().with_resolution(0.5).unwrap();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        let mut near = 0;
        for i in 1..100 {
            for j in 1..50 {
                let (x, y) = (i as f64 * 0.0503, j as f64 * 0.0497);
                let truth = field.clearance_exact(Point::new(x, y));
                let got = map.clearance(x, y, 0.0, 10.0);
                assert!(got <= truth + 1e-9, "({x}, {y}): {got} > {truth}");
                assert!(got >= truth - 0.75 * 0.5, "({x}, {y}): {got} vs {truth}");
                if truth < 0.04 {
                    near += 1;
                    assert!((got - truth).abs() < 1e-9, "({x}, {y}): {got} vs {truth}");
                }
            }
        }
        assert!(near > 10, "{near}");
    }

    /// No sensed obstacle: the cap (or the map's value), whether or not
    /// the empty set is marked as of one radius.
    #[test]
    fn no_obstacle_leaves_the_cap() {
        let mut o = DwaScratch::default();
        for uniform in [false, true] {
            o.uniform = uniform;
            assert_eq!(clearance_at(None, &o, 1.0, 2.0, 0.5, 0.3, 2.5), 2.5);
        }
    }

    /// Four or more obstacles of one radius (the four-lane loop) are also
    /// met at their predicted positions.
    #[test]
    fn uniform_obstacles_are_checked_at_their_predicted_positions() {
        let mut o = DwaScratch::default();
        for k in 0..5 {
            o.ox.push(10.0 * f64::from(k));
            o.oy.push(0.0);
            o.vx.push(0.25);
            o.vy.push(0.5);
            o.reach.push(0.5);
        }
        o.uniform = true;
        // At tau = 2 s obstacle k is at (10 k + 0.5, 1).
        for k in 0..5 {
            let x = 10.0 * f64::from(k) + 0.5;
            let c = clearance_at(None, &o, x, 1.0, 2.0, 0.0, 10.0);
            assert!((c + 0.5).abs() < 1e-12, "{k}: {c}");
            let c = clearance_at(None, &o, x, 4.0, 2.0, 0.0, 10.0);
            assert!((c - 2.5).abs() < 1e-12, "{k}: {c}");
        }
    }

    /// Off the map, at infinity included, the probe reads `-inflate` (the
    /// outside is blocked), whatever the cap.
    #[test]
    fn off_the_map_the_probe_reads_minus_the_inflation() {
        let g = probe_grid();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        for (x, y) in [
            (-0.5, 2.5),
            (10.5, 2.5),
            (4.5, -0.5),
            (4.5, 5.5),
            (f64::INFINITY, 2.5),
            (4.5, f64::INFINITY),
            (f64::NAN, 2.5),
        ] {
            for cap in [0.05, 2.0] {
                assert_eq!(map.clearance(x, y, 0.3, cap), -0.3, "({x}, {y}) cap {cap}");
            }
        }
    }

    /// Far from the walls with a cap above the clearance, the probe stays
    /// at or below the truth: on an open 16 x 16 map of 1 m cells, 8 m at
    /// the centre, and the quick exit does not return the cap of 10 m.
    #[test]
    fn far_from_the_walls_the_probe_stays_below_a_larger_cap() {
        let rows: Vec<String> = (0..16).map(|_| ".".repeat(16)).collect();
        let g = Grid::from_rows(&rows).unwrap();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        assert!((map.clearance(8.0, 8.0, 0.0, 10.0) - 8.0).abs() < 1e-9);
        for i in 0..=40 {
            for j in 0..=40 {
                let (x, y) = (4.0 + 0.2 * f64::from(i), 4.0 + 0.2 * f64::from(j));
                let truth = field.clearance_exact(Point::new(x, y));
                for (inflate, cap) in [(0.0, 10.0), (0.5, 9.0)] {
                    let got = map.clearance(x, y, inflate, cap);
                    assert!(got <= truth - inflate + 1e-9, "({x}, {y}): {got} > {truth}");
                    assert!(
                        got >= truth - inflate - 0.75,
                        "({x}, {y}): {got} vs {truth}"
                    );
                }
            }
        }
    }

    /// Where the corner bound less the inflation is exactly a tenth of a
    /// cell, the bound is the answer (the exact clearance decides only
    /// below it). On 10 m cells a tenth is exactly 1.0, and an inflation
    /// of the bound less 1.0 makes the value exactly 1.0 at points where
    /// the bound is below the truth.
    #[test]
    fn a_bound_of_exactly_a_tenth_of_a_cell_is_not_made_exact() {
        let g = probe_grid().with_resolution(10.0).unwrap();
        let field = DistanceField::new(&g);
        let map = MapProbe::new(&field, &g);
        assert_eq!(0.1 * 10.0, 1.0);
        let mut at_the_tenth = 0;
        for i in 1..190 {
            for j in 1..95 {
                let (x, y) = (0.1 + i as f64 * 0.503, 0.1 + j as f64 * 0.497);
                let bound = map.clearance(x, y, 0.0, 1e9);
                let inflate = bound - 1.0;
                let truth = field.clearance_exact(Point::new(x, y));
                if !(inflate > 0.0 && bound - inflate == 1.0 && truth - inflate > 1.0 + 1e-9) {
                    continue;
                }
                at_the_tenth += 1;
                assert_eq!(map.clearance(x, y, inflate, 1e9), 1.0, "({x}, {y})");
                // Just above the tenth, the bound as well; just below, the truth.
                let above = map.clearance(x, y, inflate - 1e-6, 1e9);
                assert!((above - (1.0 + 1e-6)).abs() < 1e-9, "({x}, {y}): {above}");
                let below = map.clearance(x, y, inflate + 1e-6, 1e9);
                assert!(
                    (below - (truth - inflate - 1e-6)).abs() < 1e-9,
                    "({x}, {y}): {below}"
                );
            }
        }
        assert!(at_the_tenth > 10, "{at_the_tenth}");
    }
}
