//! The paper's study as data gives today's numbers: the summary and peak tables equal the copies
//! stored before the loop became a library (tests/data, written by `exoloop study` then) to 1e-12,
//! and the per-run columns keep their names and order.

use exo_sim::study::{Study, StudyResults, level_text, run_study};
use std::path::Path;

fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name);
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(str::to_string).collect();
    (head, lines.map(|l| l.split(',').map(str::to_string).collect()).collect())
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

fn paper() -> StudyResults {
    run_study(&Study::paper().unwrap(), 0, |_| {}).unwrap()
}

#[test]
fn the_study_writes_todays_numbers() {
    let r = paper();
    let (head, rows) = read_csv("paper_study_summary.csv");
    assert_eq!(
        head,
        [
            "speed",
            "load_kg",
            "measure",
            "unassisted_rms",
            "assisted_rms",
            "reduction_percent",
            "paper_reduction_percent"
        ]
    );
    let summary = r.summary();
    assert_eq!(summary.len(), rows.len());
    for (s, row) in summary.iter().zip(&rows) {
        assert_eq!(level_text(&s.group[0].1), row[0]);
        assert_eq!(level_text(&s.group[1].1), row[1]);
        assert_eq!(s.measure, row[2]);
        for (x, cell) in [s.baseline_rms, s.treatment_rms, s.reduction_percent].iter().zip(&row[3..6]) {
            let y: f64 = cell.parse().unwrap();
            assert!(close(*x, y), "{row:?}: {x} vs {y}");
        }
        assert_eq!(s.reference_percent, row[6].parse().ok());
    }
    let (head, rows) = read_csv("paper_study_peaks.csv");
    assert_eq!(head, ["speed", "load_kg", "strap_normal_peak_n", "strap_shear_peak_n", "flexor_tension_peak_n"]);
    let peaks = r.peaks();
    assert_eq!(peaks.len(), rows.len());
    for (p, row) in peaks.iter().zip(&rows) {
        assert_eq!(level_text(&p.group[0].1), row[0]);
        assert_eq!(level_text(&p.group[1].1), row[1]);
        for (x, cell) in p.values.iter().zip(&row[2..]) {
            let y: f64 = cell.parse().unwrap();
            assert!(close(*x, y), "{row:?}: {x} vs {y}");
        }
    }
    // the paper's peak strap forces beside ours
    assert_eq!(peaks[2].reference, vec![Some(80.0), Some(160.0), None]);
}

#[test]
fn run_columns_keep_their_names() {
    let r = paper();
    let expected = "time,q_ref,r_elbow_flex,r_elbow_flex_speed,TRIlong_activation,TRIlat_activation,TRImed_activation,\
        BIClong_activation,BICshort_activation,BRA_activation,TRIlong_excitation,TRIlat_excitation,TRImed_excitation,\
        BIClong_excitation,BICshort_excitation,BRA_excitation,flexor_activation,muscle_moment,device_moment,\
        joint_reaction_force,flexor_tension,extensor_tension,strap_normal_force,strap_shear_force,metabolic_rate,\
        so_status,biceps_activation,metabolic_rate_no_basal";
    for run in &r.runs {
        let names = run.result.column_names().join(",");
        assert!(names.starts_with(expected), "{}: {names}", run.spec.name);
        assert_eq!(run.result.n_samples(), if run.spec.name.starts_with("fast") { 121 } else { 241 });
    }
    let n = r.runs[0].result.column_names().len();
    assert_eq!(r.runs[0].result.column_names()[28..n], ["saturated_excitations", "device_limited"]);
    assert_eq!(r.runs[0].result.unit("muscle_moment"), Some("N·m"));
}
