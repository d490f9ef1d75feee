//! The Pareto front of (time, error) points, which points are dominated
//! and by what, and how one renderer's front stands against another's.
//!
//! A point dominates another when it is no slower and no less accurate,
//! and better in one of the two. The front is the set of points that no
//! point dominates, in order of time.

/// A point of the plane: time and error, both to be minimised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeError {
    pub time: f64,
    pub error: f64,
}

impl TimeError {
    pub fn dominates(&self, o: &TimeError) -> bool {
        self.time <= o.time && self.error <= o.error && (self.time < o.time || self.error < o.error)
    }
}

/// Indices of the points on the front, fastest first.
pub fn front(points: &[TimeError]) -> Vec<usize> {
    let mut f: Vec<usize> = (0..points.len())
        .filter(|&i| !points.iter().any(|q| q.dominates(&points[i])))
        .collect();
    f.sort_by(|&a, &b| points[a].time.total_cmp(&points[b].time).then(a.cmp(&b)));
    // Equal points: keep the first only.
    f.dedup_by(|a, b| points[*a] == points[*b]);
    f
}

/// For each point: `None` on the front, else the index of the front point
/// that dominates it with the least time (the one to pick instead).
pub fn dominated_by(points: &[TimeError]) -> Vec<Option<usize>> {
    let f = front(points);
    (0..points.len())
        .map(|i| {
            if f.contains(&i) {
                return None;
            }
            f.iter()
                .copied()
                .filter(|&j| points[j].dominates(&points[i]) || points[j] == points[i])
                .min_by(|&a, &b| points[a].time.total_cmp(&points[b].time))
        })
        .collect()
}

/// Where front `ours` does not lie below and left of front `theirs`: for
/// each point of `theirs` that no point of `ours` dominates or equals,
/// how much slower `ours` is at that error (the fastest of `ours` at no
/// more error: its time ÷ theirs; `None` when `ours` never gets that low)
/// and how much less accurate at that time (the most accurate of `ours`
/// at no more time: its error ÷ theirs; `None` when `ours` is never that fast).
#[derive(Clone, Debug, PartialEq)]
pub struct Shortfall {
    pub theirs: usize,
    pub time_ratio: Option<f64>,
    pub error_ratio: Option<f64>,
}

pub fn shortfalls(ours: &[TimeError], theirs: &[TimeError]) -> Vec<Shortfall> {
    front(theirs)
        .into_iter()
        .filter(|&j| {
            !ours
                .iter()
                .any(|o| o.dominates(&theirs[j]) || *o == theirs[j])
        })
        .map(|j| {
            let t = theirs[j];
            let time_ratio = ours
                .iter()
                .filter(|o| o.error <= t.error)
                .map(|o| o.time / t.time)
                .min_by(f64::total_cmp);
            let error_ratio = ours
                .iter()
                .filter(|o| o.time <= t.time)
                .map(|o| o.error / t.error)
                .min_by(f64::total_cmp);
            Shortfall {
                theirs: j,
                time_ratio,
                error_ratio,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(time: f64, error: f64) -> TimeError {
        TimeError { time, error }
    }

    #[test]
    fn the_front_keeps_only_undominated_points() {
        // 1 and 3 are on the front; 0 is slower and worse than 1; 2 is
        // slower than 1 at the same error; 4 equals 3.
        let pts = [
            p(2.0, 2.0),
            p(1.0, 1.0),
            p(3.0, 1.0),
            p(4.0, 0.1),
            p(4.0, 0.1),
        ];
        assert_eq!(front(&pts), vec![1, 3]);
        assert_eq!(
            dominated_by(&pts),
            vec![Some(1), None, Some(1), None, Some(3)]
        );
    }

    #[test]
    fn shortfalls_say_where_and_by_how_much() {
        let ours = [p(1.0, 1.0), p(10.0, 0.01)];
        // Theirs at (0.5, 2): ours is never that fast (no error ratio) and
        // at error ≤ 2 ours takes 1.0: twice the time. (20, 0.1) is dominated.
        let theirs = [p(0.5, 2.0), p(20.0, 0.1)];
        let s = shortfalls(&ours, &theirs);
        assert_eq!(
            s,
            vec![Shortfall {
                theirs: 0,
                time_ratio: Some(2.0),
                error_ratio: None
            }]
        );
        // A front that ours dominates everywhere leaves no shortfall.
        assert!(shortfalls(&ours, &[p(2.0, 1.5), p(11.0, 0.01)]).is_empty());
    }
}
