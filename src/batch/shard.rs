//! Splitting a sweep into shards, `--shard K/N`, for a job array (docs/cluster.md): shard K of N
//! runs its own cases into its own part of the output folder, and `bladesail merge` joins the
//! parts into the table one process would have written.
//!
//! The split is a pure function of the sweep's cases, so every task of an array computes the
//! same one without talking to the others. A plain `index % N` would follow the grid's period:
//! with engagement and disengagement as the fastest axis and N even, the even shards would get
//! every engagement. So the cases are ranked by their cost (lane-steps, heaviest first), then by
//! their manoeuvre (engagements and disengagements of one cost each spread over every shard),
//! then by index, and dealt round robin with the starting shard turned by one each round. Each
//! round of N ranks gives every shard one case, so shard sizes differ by at most one case and,
//! the rounds going from heavy to light, lane-step totals by at most the heaviest case's; the
//! turn spreads a grid axis whose length divides N over the shards instead of giving each shard
//! one of its values.

use serde::{Deserialize, Serialize};

/// Shard `index` of `count` (0 ≤ index < count), as `--shard K/N` and `$SLURM_ARRAY_TASK_ID`
/// number them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// The most shards a sweep may be split into: far above any array a scheduler takes (Slurm's
/// default `MaxArraySize` is 1 001), low enough that a typo is caught.
pub const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// `K/N` with 0 ≤ K < N ≤ [`MAX_SHARDS`].
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || {
            format!(
                "`{text}` is not a shard: give K/N with 0 ≤ K < N ≤ {MAX_SHARDS}, e.g. 0/4 \
                 (K counts from 0, as $SLURM_ARRAY_TASK_ID does)"
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The part's folder inside the sweep's output folder: `shard-K-of-N`.
    pub fn folder_name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What the split needs to know of a case.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CaseCost {
    /// Lane-steps: blades × time steps.
    pub lane_steps: u64,
    /// The manoeuvre's profile (`engage`, `disengage`).
    pub manoeuvre: String,
}

/// The shard (0..count) of every case, in case order (module docs).
pub fn assign(costs: &[CaseCost], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| {
        costs[b]
            .lane_steps
            .cmp(&costs[a].lane_steps)
            .then_with(|| costs[a].manoeuvre.cmp(&costs[b].manoeuvre))
            .then(a.cmp(&b))
    });
    let mut shard_of = vec![0; costs.len()];
    for (rank, &case) in order.iter().enumerate() {
        shard_of[case] = (rank % count + rank / count) % count;
    }
    shard_of
}

/// The cases of `shard`, in index order.
pub fn cases_of(costs: &[CaseCost], shard: Shard) -> Vec<usize> {
    assign(costs, shard.count)
        .into_iter()
        .enumerate()
        .filter(|&(_, s)| s == shard.index)
        .map(|(i, _)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Winds slowest, manoeuvres fastest, as a sweep file lists them.
    fn grid(manoeuvres: &[&str], winds: usize, steps: impl Fn(usize) -> u64) -> Vec<CaseCost> {
        let mut costs = Vec::new();
        for w in 0..winds {
            for m in manoeuvres {
                costs.push(CaseCost {
                    lane_steps: steps(w),
                    manoeuvre: m.to_string(),
                });
            }
        }
        costs
    }

    #[test]
    fn shards_parse_as_k_of_n_from_zero() {
        assert_eq!(Shard::parse("0/4"), Ok(Shard { index: 0, count: 4 }));
        assert_eq!(Shard::parse("3/4").unwrap().folder_name(), "shard-3-of-4");
        for bad in ["4/4", "1/0", "-1/4", "1", "a/b", "0/200000", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains("0 ≤ K < N"), "{bad}: {e}");
        }
    }

    #[test]
    fn every_case_is_in_exactly_one_shard() {
        let costs = grid(&["engage", "disengage"], 13, |w| 100 + w as u64);
        for count in 1..=9 {
            let mut seen = vec![0; costs.len()];
            for index in 0..count {
                for case in cases_of(&costs, Shard { index, count }) {
                    seen[case] += 1;
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{count} shards: {seen:?}");
        }
    }

    #[test]
    fn engagements_and_disengagements_of_a_period_two_grid_spread_over_an_even_split() {
        // Engage/disengage is the fastest axis: `index % 4` would give shards 0 and 2 only
        // engagements. Equal costs, so only the manoeuvre and the index order the deal.
        let costs = grid(&["engage", "disengage"], 12, |_| 500);
        for index in 0..4 {
            let cases = cases_of(&costs, Shard { index, count: 4 });
            let engage = cases.iter().filter(|&&c| costs[c].manoeuvre == "engage").count();
            assert_eq!((cases.len(), engage), (6, 3), "shard {index}: {cases:?}");
        }
    }

    #[test]
    fn heavy_and_light_cases_balance_to_within_one_case() {
        // Costs rise with the wind, the slow axis: a block split would load the last shard most.
        let costs = grid(&["engage", "disengage"], 10, |w| 1000 * (1 + w as u64));
        let heaviest = costs.iter().map(|c| c.lane_steps).max().unwrap();
        for count in [2, 3, 4, 7] {
            let loads: Vec<u64> = (0..count)
                .map(|index| {
                    cases_of(&costs, Shard { index, count })
                        .iter()
                        .map(|&c| costs[c].lane_steps)
                        .sum()
                })
                .collect();
            let spread = loads.iter().max().unwrap() - loads.iter().min().unwrap();
            assert!(spread <= heaviest, "{count} shards: loads {loads:?}");
        }
    }

    #[test]
    fn an_axis_as_long_as_the_split_is_spread_over_every_shard() {
        // Four winds fastest, equal costs, 4 shards: `index % 4` would give each shard one wind.
        let costs: Vec<CaseCost> = (0..24)
            .map(|_| CaseCost {
                lane_steps: 10,
                manoeuvre: "engage".into(),
            })
            .collect();
        for index in 0..4 {
            let winds: std::collections::BTreeSet<usize> = cases_of(&costs, Shard { index, count: 4 })
                .iter()
                .map(|c| c % 4)
                .collect();
            assert_eq!(winds.len(), 4, "shard {index}: winds {winds:?}");
        }
    }
}
