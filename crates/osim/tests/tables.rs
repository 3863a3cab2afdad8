//! Storage (.sto/.mot) and CSV tables: header conventions, located errors, atomic round trips.

use std::path::PathBuf;

use exo_osim::*;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data").join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("exo-osim-tables");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

fn tmp_of(p: &std::path::Path) -> PathBuf {
    PathBuf::from(format!("{}.tmp", p.display()))
}

#[test]
fn sto_with_header() {
    let t = read_table(&data("states.sto")).unwrap();
    assert_eq!(t.name, "arm states");
    assert_eq!(t.labels, ["time", "r_shoulder_elev", "r_elbow_flex"]);
    assert_eq!(t.rows.len(), 3);
    assert_eq!(t.rows[2], [0.02, 0.12, -2.5e-3]);
    assert!(!t.in_degrees);
    assert_eq!(t.column("r_elbow_flex"), Some(2));
    assert_eq!(t.column("nope"), None);
    assert_eq!(t.column_values("time").unwrap(), [0.0, 0.01, 0.02]);
}

#[test]
fn mot_without_version_is_in_degrees() {
    let t = read_table(&data("ik_noversion.mot")).unwrap();
    assert!(t.in_degrees);
    assert_eq!(t.rows[1], [1.0, 15.0, 25.0]);
    // same content named .sto (version absent) is radians unless the sentence says degrees
    let s = read_table(&data("simm.sto")).unwrap();
    assert!(s.in_degrees, "'Angles are in degrees.' sets degrees");
    assert_eq!(s.labels, ["time", "r_shoulder_elev", "r_elbow_flex"], "space-separated labels accepted");
    assert_eq!(s.name, "simm motion");
}

#[test]
fn csv_reads_and_reports_bad_cells_with_line_and_column() {
    let t = read_table(&data("good.csv")).unwrap();
    assert_eq!(t.labels, ["time", "a", "b"]);
    assert_eq!(t.rows, vec![vec![0.0, 1.0, 2.0], vec![0.5, -3e-2, 4.0]]);
    assert_eq!(t.column("missing"), None);

    let e = read_table(&data("bad_cell.csv")).unwrap_err();
    let OsimError::Table { line, column, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*line, *column), (3, Some(2)));
    let s = e.to_string();
    assert!(s.contains("bad_cell.csv:3:2") && s.contains("'abc'") && s.contains("column 'a'"), "{s}");

    let e = read_table(&data("short_row.csv")).unwrap_err();
    let OsimError::Table { line, column, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*line, *column), (3, Some(3)));
    assert!(e.to_string().contains("expected 3 cells"), "{e}");

    let e = read_table(&data("nothing_here.sto")).unwrap_err();
    assert!(matches!(e, OsimError::FileNotFound { .. }));
}

#[test]
fn truncated_storage_is_an_error() {
    let p = scratch("truncated.sto");
    std::fs::write(&p, "t\nversion=1\nnRows=3\nnColumns=2\nendheader\ntime\tx\n0\t1\n1\t2\n").unwrap();
    let e = read_table(&p).unwrap_err();
    assert!(e.to_string().contains("nRows=3") && e.to_string().contains("2 data rows"), "{e}");
    std::fs::write(&p, "t\nversion=1\nendheader\ntime\tx\n0\t1\n1\tx2\n").unwrap();
    let e = read_table(&p).unwrap_err();
    assert!(e.to_string().contains("truncated.sto:6:2"), "{e}");
}

fn awkward_rows() -> Vec<Vec<f64>> {
    (0..50)
        .map(|i| {
            let t = i as f64 * 0.01;
            vec![t, (t * 7.3).sin() / 3.0, 1.0e-300 * (i as f64 + 1.0), -6.02e23 / (i as f64 + 1.0), 1.0 / 3.0]
        })
        .collect()
}

#[test]
fn sto_and_csv_round_trip_bit_exact_and_leave_no_tmp() {
    let labels = ["time", "q", "tiny", "huge", "third"];
    let rows = awkward_rows();
    let p = scratch("round.sto");
    write_sto(&p, "round trip", &labels, &rows, true).unwrap();
    assert!(!tmp_of(&p).exists());
    let t = read_table(&p).unwrap();
    assert_eq!(t.name, "round trip");
    assert!(t.in_degrees);
    assert_eq!(t.labels, labels);
    assert_eq!(t.rows.len(), rows.len());
    for (a, b) in t.rows.iter().zip(rows.iter()) {
        for (x, y) in a.iter().zip(b.iter()) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
    }
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(
        text.starts_with("round trip\nversion=1\nnRows=50\nnColumns=5\ninDegrees=yes\nendheader\ntime\tq\t"),
        "{text}"
    );

    let c = scratch("round.csv");
    write_csv(&c, &labels, &rows).unwrap();
    assert!(!tmp_of(&c).exists());
    let t = read_table(&c).unwrap();
    assert_eq!(t.labels, labels);
    assert_eq!(t.rows, rows);
}

#[test]
fn streaming_writer_counts_rows_and_commits_on_finish() {
    let p = scratch("stream.sto");
    let mut w = TableWriter::create(&p, TableFormat::Sto { title: "stream".into(), in_degrees: false }, &["time", "x"])
        .unwrap();
    for i in 0..1000 {
        w.push_row(&[i as f64 * 1e-3, (i as f64).sqrt()]).unwrap();
    }
    assert!(!p.exists(), "nothing under the final name before finish");
    assert!(tmp_of(&p).exists());
    assert_eq!(w.rows_written(), 1000);
    w.finish().unwrap();
    assert!(!tmp_of(&p).exists());
    let t = read_table(&p).unwrap();
    assert_eq!(t.rows.len(), 1000);
    assert_eq!(t.rows[999][1], 999f64.sqrt());
}

#[test]
fn failed_or_abandoned_writes_leave_no_tmp_and_keep_the_old_file() {
    let p = scratch("keep.csv");
    write_csv(&p, &["a", "b"], &[[1.0, 2.0]]).unwrap();
    let before = std::fs::read_to_string(&p).unwrap();
    // a short row fails mid-way
    let e = write_csv(&p, &["a", "b"], &[vec![1.0, 2.0], vec![3.0]]).unwrap_err();
    assert!(matches!(e, OsimError::Write { .. }) && e.to_string().contains("row 2"), "{e}");
    assert!(!tmp_of(&p).exists());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), before);
    // a streaming writer dropped without finish
    {
        let mut w = TableWriter::create(&p, TableFormat::Csv, &["a", "b"]).unwrap();
        w.push_row(&[5.0, 6.0]).unwrap();
    }
    assert!(!tmp_of(&p).exists());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), before);
    // text
    let j = scratch("out.json");
    write_text_atomic(&j, "{\"ok\": true}\n").unwrap();
    assert_eq!(std::fs::read_to_string(&j).unwrap(), "{\"ok\": true}\n");
    assert!(!tmp_of(&j).exists());
    // unwritable destination: error names the path, nothing left behind
    let bad = scratch("no_dir").join("x.sto");
    let e = write_sto(&bad, "t", &["time"], &[[0.0]], false).unwrap_err();
    assert!(e.to_string().contains("no_dir"), "{e}");
}

#[test]
fn reference_csvs_read() {
    let Some(shared) = exo_osim::shared_or_skip(module_path!()) else {
        return;
    };
    let t = read_table(&shared.join("reference/opensim/forward_a.csv")).unwrap();
    assert_eq!(t.labels[0], "time");
    assert!(t.column("TRIlong_activation").is_some());
    assert!(t.rows.len() > 10);
    // every reference table reads
    for e in std::fs::read_dir(shared.join("reference/opensim")).unwrap() {
        let p = e.unwrap().path();
        // the timing table has text columns (case names): not a numeric table
        if p.extension().is_some_and(|x| x == "csv") && !p.ends_with("opensim_forward_timing.csv") {
            read_table(&p).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}
