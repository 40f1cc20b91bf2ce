//! Blade histories as one long Parquet table: a row per case, blade and kept step, with the
//! quantities the thesis plots (Fig. 9.14, Eq. 9.8); units in the column names.

use crate::error::Result;
use crate::output::parquet;
use crate::records::BladeSample;
use std::path::Path;

type Field = (&'static str, fn(&BladeSample) -> f64);

const FIELDS: [Field; 17] = [
    ("time_s", |s| s.time_s),
    ("hub_speed_rad_s", |s| s.hub_speed_rad_s),
    ("azimuth_deg", |s| s.azimuth_rad.to_degrees()),
    ("tip_total_pct_r", |s| s.tip_total_pct_r),
    ("tip_elastic_pct_r", |s| s.tip_elastic_pct_r),
    ("flap_angle_deg", |s| s.flap_angle_deg),
    ("lag_angle_deg", |s| s.lag_angle_deg),
    ("flap_link_force_n", |s| s.flap_link_force_n),
    ("root_force_1_n", |s| s.root_force_n[0]),
    ("root_force_2_n", |s| s.root_force_n[1]),
    ("root_force_3_n", |s| s.root_force_n[2]),
    ("root_moment_1_nm", |s| s.root_moment_nm[0]),
    ("root_moment_2_nm", |s| s.root_moment_nm[1]),
    ("root_moment_3_nm", |s| s.root_moment_nm[2]),
    ("tip_twist_deg", |s| s.tip_twist_deg),
    ("voltage_v", |s| s.voltage_v),
    ("stop_penetration_m", |s| s.stop_penetration_m),
];

/// One blade's kept samples within a case.
pub struct BladeHistory<'a> {
    pub case_index: usize,
    pub blade: usize,
    pub samples: &'a [BladeSample],
}

/// Writes the histories atomically: columns `case_index`, `blade`, then [`FIELDS`].
pub fn write_histories(path: &Path, histories: &[BladeHistory]) -> Result<()> {
    let mut columns: Vec<(String, Vec<f64>)> = ["case_index", "blade"]
        .into_iter()
        .chain(FIELDS.iter().map(|(name, _)| *name))
        .map(|name| (name.to_string(), Vec::new()))
        .collect();
    for h in histories {
        for s in h.samples {
            columns[0].1.push(h.case_index as f64);
            columns[1].1.push(h.blade as f64);
            for (col, (_, get)) in columns[2..].iter_mut().zip(FIELDS.iter()) {
                col.1.push(get(s));
            }
        }
    }
    parquet::write_f64_table(path, &columns)
}
