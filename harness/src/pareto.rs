//! The Pareto front of (cost, error) points: those no other point beats on both.

/// For each point `(cost, error)`, whether it is on the front: no other point has a cost and an
/// error both at most its own, one of them smaller. NaN points are never on it.
pub fn front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(c, e)| {
            !c.is_nan()
                && !e.is_nan()
                && !points
                    .iter()
                    .any(|&(c2, e2)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominated_points_are_off_the_front() {
        let p = [
            (1.0, 0.5),
            (2.0, 0.1),
            (2.0, 0.4),
            (3.0, 0.1),
            (0.5, 0.9),
            (f64::NAN, 0.0),
        ];
        assert_eq!(front(&p), [true, true, false, false, true, false]);
        // Equal points are both on it.
        assert_eq!(front(&[(1.0, 1.0), (1.0, 1.0)]), [true, true]);
    }
}
