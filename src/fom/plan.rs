//! The order in which a crossing's probes are taken when one side costs less to probe.
//!
//! A crossing on an edge is looked for on a grid of `w` slots between two nodes that
//! disagree: the answer is the slot where membership changes, whatever order the grid
//! points are probed in (where membership is monotone along the edge). Bisection takes
//! log2 w probes. On a spatial edge the probes on one side are cheap (one solve from a
//! warm start settles them, `edges::Edge::bits_at`) and those on the other side are a
//! whole self-motion search, tens of times dearer; probing from the cheap side in
//! short steps then takes more probes but fewer dear ones. [`Plan`] is the order that
//! minimises the expected cost with the crossing uniform over the slots, by dynamic
//! programming over the bracket's width: C(1) = 0 and
//! C(w) = min over k in 1..w of (k/w) (ratio + C(k)) + ((w - k)/w) (1 + C(w - k)),
//! where a probe k slots from the cheap end costs `ratio` when it falls past the
//! crossing (the bracket becomes those k slots) and 1 otherwise. With ratio 1 the plan
//! is a bisection; with ratio 32 or more it is a scan from the cheap end, one slot at a
//! time.

/// The best first probe for every bracket width up to a maximum.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// `step[w]`: for a bracket of w slots, how many slots from its cheap end to probe
    /// (1..w); `step[0]` and `step[1]` are unused.
    step: Vec<usize>,
}

impl Plan {
    /// The plan for brackets of up to `width` slots whose dear probes cost `ratio`
    /// times the cheap ones (ratio >= 1). O(width^2): meant for widths of at most a
    /// few hundred slots.
    pub fn new(width: usize, ratio: f64) -> Self {
        let mut cost = vec![0.0; width + 1];
        let mut step = vec![0; width + 1];
        for w in 2..=width {
            let (mut best, mut arg) = (f64::INFINITY, 1);
            for k in 1..w {
                let p = k as f64 / w as f64;
                let c = p * (ratio + cost[k]) + (1.0 - p) * (1.0 + cost[w - k]);
                if c < best {
                    (best, arg) = (c, k);
                }
            }
            cost[w] = best;
            step[w] = arg;
        }
        Plan { step }
    }

    /// The bracket (lo, lo + 1), in slots 0..=width, where membership changes between
    /// slot 0 and slot `width` (the plan's width). `keeps(s)` is whether grid point s
    /// is on slot 0's side; `cheap_low` whether slot 0's side is the cheap one.
    pub fn find(&self, cheap_low: bool, mut keeps: impl FnMut(usize) -> bool) -> (usize, usize) {
        let (mut lo, mut hi) = (0, self.step.len() - 1);
        while hi - lo > 1 {
            let k = self.step[hi - lo];
            let at = if cheap_low { lo + k } else { hi - k };
            if keeps(at) {
                lo = at;
            } else {
                hi = at;
            }
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::Plan;

    /// Whatever the ratio and the cheap side, a monotone membership gives the one
    /// bracket where it changes, the one bisection finds.
    #[test]
    fn every_plan_finds_the_crossing() {
        for ratio in [1.0, 4.0, 8.0, 32.0, 100.0] {
            for width in [2, 3, 7, 32, 64] {
                let plan = Plan::new(width, ratio);
                for crossing in 0..width {
                    for cheap_low in [true, false] {
                        let mut probes = Vec::new();
                        let found = plan.find(cheap_low, |s| {
                            probes.push(s);
                            s <= crossing
                        });
                        assert_eq!(found, (crossing, crossing + 1), "{ratio} {width}");
                        let mut distinct = probes.clone();
                        distinct.sort();
                        distinct.dedup();
                        assert_eq!(distinct.len(), probes.len(), "a slot probed twice");
                        assert!(probes.iter().all(|&s| 0 < s && s < width));
                    }
                }
            }
        }
    }

    /// With equal costs the plan halves; with dear probes far dearer it scans from the
    /// cheap end; in between the expected dear probes fall below bisection's.
    #[test]
    fn the_plan_follows_the_ratio() {
        let even = Plan::new(32, 1.0);
        for w in [2, 4, 8, 16, 32] {
            assert_eq!(even.step[w], w / 2);
        }
        let scan = Plan::new(32, 40.0);
        assert!((2..=32).all(|w| scan.step[w] == 1));
        // Dear probes per crossing, averaged over the 32 crossings, cheap side low.
        let dear = |plan: &Plan| {
            (0..32)
                .map(|c| {
                    let mut n = 0;
                    plan.find(true, |s| {
                        n += usize::from(s > c);
                        s <= c
                    });
                    n as f64
                })
                .sum::<f64>()
                / 32.0
        };
        assert_eq!(dear(&even), 2.5);
        assert_eq!(dear(&scan), 31.0 / 32.0);
        let mid = Plan::new(32, 8.0);
        assert!(dear(&scan) < dear(&mid) && dear(&mid) < dear(&even));
    }
}
