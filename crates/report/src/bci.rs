//! The brain-computer interface report (issue 10, item 4): ERD/ERS time-frequency maps of C3,
//! Cz and C4 per class (baseline-normalised), the decoder's cross-validated accuracy and kappa
//! per fold against the chance bound, the cue-to-detection latencies, and the arm following the
//! EEG with the suit on and off. [`write_bci_report`] draws the figures (PNG and SVG, plotters,
//! DejaVu Sans) and writes `bci_summary.json` and `bci_summary.md`.

use crate::ReportError;
use exo_bci::erd::ErdMap;
use exo_bci::evaluate::Evaluation;
use exo_bci::intention::Cue;
use exo_bci::online::CueSummary;
use exo_osim::format_number;
use exo_sim::RunResult;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Everything the BCI report shows.
pub struct BciReport {
    /// What the EEG is (file name) and the decoder's settings, in words.
    pub description: String,
    /// ERD/ERS maps, one panel per class and channel.
    pub erd: ErdMap,
    /// The cross-validated evaluation.
    pub evaluation: Evaluation,
    /// The online detections against the cues.
    pub detections: CueSummary,
    /// The recording's cues.
    pub cues: Vec<Cue>,
    /// The loop runs: (label, result), e.g. ("assisted", …), ("unassisted", …).
    pub runs: Vec<(String, RunResult)>,
    /// The coordinate the BCI drives (its measured column).
    pub coordinate: String,
}

const SIZE: (u32, u32) = (1600, 1000);
const INK: RGBColor = RGBColor(30, 30, 30);
const ASSISTED: RGBColor = RGBColor(0, 114, 178);
const UNASSISTED: RGBColor = RGBColor(85, 85, 85);
const DOWN: RGBColor = RGBColor(213, 94, 0);
const UP: RGBColor = RGBColor(0, 158, 115);
const CHANCE: RGBColor = RGBColor(204, 121, 167);

fn fonts() -> Result<(), ReportError> {
    static F: OnceLock<bool> = OnceLock::new();
    let ok = *F.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok { Ok(()) } else { Err(ReportError::Font("DejaVu Sans")) }
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Normal)).color(&INK)
}

fn bold(size: f64) -> TextStyle<'static> {
    TextStyle::from(FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)).color(&INK)
}

type Area<'a, DB> = DrawingArea<DB, Shift>;
type DrawResult = Result<(), String>;

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Diverging colour of an ERD value: blue for desynchronisation, red for synchronisation.
fn erd_colour(v: f64, limit: f64) -> RGBColor {
    let x = (v / limit).clamp(-1.0, 1.0);
    let mix = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if x < 0.0 {
        let t = -x;
        RGBColor(mix(247.0, 33.0, t), mix(247.0, 102.0, t), mix(247.0, 172.0, t))
    } else {
        RGBColor(mix(247.0, 178.0, x), mix(247.0, 24.0, x), mix(247.0, 43.0, x))
    }
}

fn class_colour(code: u16, classes: [u16; 2]) -> RGBColor {
    if code == classes[0] { DOWN } else { UP }
}

fn draw_erd_maps<DB: DrawingBackend>(root: &Area<DB>, r: &BciReport) -> DrawResult {
    root.fill(&WHITE).map_err(e2s)?;
    let (title, body) = root.split_vertically(80);
    title
        .draw_text("ERD/ERS time-frequency maps (band power vs the baseline [−1.5, −0.5) s, %)", &bold(30.0), (30, 20))
        .map_err(e2s)?;
    let (grid, bar) = body.split_horizontally(SIZE.0 - 130);
    let classes: Vec<u16> = {
        let mut c: Vec<u16> = r.erd.panels.iter().map(|p| p.code).collect();
        c.dedup();
        c
    };
    let channels: Vec<String> = {
        let mut c: Vec<String> = Vec::new();
        for p in &r.erd.panels {
            if !c.contains(&p.channel) {
                c.push(p.channel.clone());
            }
        }
        c
    };
    let cells = grid.split_evenly((classes.len().max(1), channels.len().max(1)));
    let limit = 100.0;
    let t0 = *r.erd.time_s.first().unwrap_or(&0.0);
    let t1 = *r.erd.time_s.last().unwrap_or(&1.0);
    let f0 = r.erd.bands_hz.first().map_or(0.0, |b| b.0);
    let f1 = r.erd.bands_hz.last().map_or(1.0, |b| b.1);
    let dt = if r.erd.time_s.len() > 1 { r.erd.time_s[1] - r.erd.time_s[0] } else { 1.0 };
    for (pi, p) in r.erd.panels.iter().enumerate() {
        let cell = &cells[pi];
        let name = if p.code == 0x0306 {
            "0x0306 (down)".to_string()
        } else if p.code == 0x030C {
            "0x030C (up)".to_string()
        } else {
            exo_bci::epochs::code_name(p.code)
        };
        let mut chart = ChartBuilder::on(cell)
            .caption(format!("{name}, {}", p.channel), font(22.0))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1 + dt, f0..f1)
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("time from cue (s)")
            .y_desc("frequency (Hz)")
            .label_style(font(16.0))
            .axis_desc_style(font(17.0))
            .draw()
            .map_err(e2s)?;
        // one rectangle per (band, 4 samples): enough resolution, a small SVG
        let step = 4;
        for (b, band) in r.erd.bands_hz.iter().enumerate() {
            let row = &p.erd_pct[b];
            let mut k = 0;
            while k < row.len() {
                let k1 = (k + step).min(row.len());
                let mean = row[k..k1].iter().sum::<f64>() / (k1 - k) as f64;
                let x0 = r.erd.time_s[k];
                let x1 = r.erd.time_s[k1 - 1] + dt;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, band.0), (x1, band.1)],
                        erd_colour(mean, limit).filled(),
                    )))
                    .map_err(e2s)?;
                k = k1;
            }
        }
        chart.draw_series(LineSeries::new(vec![(0.0, f0), (0.0, f1)], INK.stroke_width(2))).map_err(e2s)?;
    }
    // colour bar
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(20)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, -limit..limit)
        .map_err(e2s)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("ERD/ERS (%)")
        .label_style(font(16.0))
        .axis_desc_style(font(17.0))
        .draw()
        .map_err(e2s)?;
    let n = 100;
    for i in 0..n {
        let v0 = -limit + 2.0 * limit * i as f64 / n as f64;
        let v1 = -limit + 2.0 * limit * (i + 1) as f64 / n as f64;
        cb.draw_series(std::iter::once(Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            erd_colour((v0 + v1) / 2.0, limit).filled(),
        )))
        .map_err(e2s)?;
    }
    Ok(())
}

fn draw_decoder<DB: DrawingBackend>(root: &Area<DB>, r: &BciReport) -> DrawResult {
    root.fill(&WHITE).map_err(e2s)?;
    let (title, body) = root.split_vertically(80);
    let ev = &r.evaluation;
    let d = &r.detections;
    title
        .draw_text(
            &format!(
                "Decoder: {:.1} % correct (κ = {}), chance bound {:.1} %; online: {} detections, {} after cues ({} correct), median latency {} s",
                100.0 * ev.accuracy,
                ev.kappa.map_or("–".into(), |k| format!("{k:.2}")),
                100.0 * ev.chance_upper_95,
                d.outcomes.len(),
                d.n_after_cue,
                d.n_correct,
                d.median_latency_s.map_or("–".into(), |l| format!("{l:.2}")),
            ),
            &bold(24.0),
            (30, 25),
        )
        .map_err(e2s)?;
    let (left, right) = body.split_horizontally(SIZE.0 / 2);
    // accuracy per fold
    let nf = ev.folds.len();
    let mut c = ChartBuilder::on(&left)
        .caption(format!("Cross-validated accuracy per fold ({nf} folds, trial i in fold i mod {nf})"), font(22.0))
        .margin(25)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..(nf as f64 - 0.5), 0.0..100.0)
        .map_err(e2s)?;
    c.configure_mesh()
        .disable_x_mesh()
        .x_labels(nf)
        .x_label_formatter(&|x| format!("fold {}", x.round() as i64))
        .x_desc("fold")
        .y_desc("accuracy (%)")
        .label_style(font(16.0))
        .axis_desc_style(font(17.0))
        .draw()
        .map_err(e2s)?;
    c.draw_series(
        ev.folds
            .iter()
            .enumerate()
            .map(|(i, a)| Rectangle::new([(i as f64 - 0.35, 0.0), (i as f64 + 0.35, 100.0 * a)], ASSISTED.filled())),
    )
    .map_err(e2s)?;
    c.draw_series(LineSeries::new(
        vec![(-0.5, 100.0 * ev.accuracy), (nf as f64 - 0.5, 100.0 * ev.accuracy)],
        INK.stroke_width(3),
    ))
    .map_err(e2s)?
    .label(format!("overall {:.1} %", 100.0 * ev.accuracy))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], INK.stroke_width(3)));
    c.draw_series(LineSeries::new(
        vec![(-0.5, 100.0 * ev.chance_upper_95), (nf as f64 - 0.5, 100.0 * ev.chance_upper_95)],
        CHANCE.stroke_width(3),
    ))
    .map_err(e2s)?
    .label(format!("95 % chance bound {:.1} %", 100.0 * ev.chance_upper_95))
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], CHANCE.stroke_width(3)));
    c.configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(INK)
        .label_font(font(16.0))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e2s)?;
    // latency histogram
    let bin = 0.25;
    let window = 6.5;
    let nb = (window / bin) as usize;
    let mut good = vec![0usize; nb];
    let mut bad = vec![0usize; nb];
    for o in &d.outcomes {
        if let (Some((_, l)), Some(ok)) = (o.after_cue, o.correct) {
            let b = ((l / bin) as usize).min(nb - 1);
            if ok { good[b] += 1 } else { bad[b] += 1 }
        }
    }
    let ymax = (0..nb).map(|b| good[b] + bad[b]).max().unwrap_or(1).max(1) as f64 + 1.0;
    let mut h = ChartBuilder::on(&right)
        .caption("Cue-to-detection latency of the online detector", font(22.0))
        .margin(25)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..window, 0.0..ymax)
        .map_err(e2s)?;
    h.configure_mesh()
        .disable_x_mesh()
        .x_desc("latency after the cue (s)")
        .y_desc("detections")
        .label_style(font(16.0))
        .axis_desc_style(font(17.0))
        .draw()
        .map_err(e2s)?;
    h.draw_series((0..nb).map(|b| {
        Rectangle::new([(b as f64 * bin + 0.02, 0.0), ((b + 1) as f64 * bin - 0.02, good[b] as f64)], UP.filled())
    }))
    .map_err(e2s)?
    .label("class decoded correctly")
    .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], UP.filled()));
    h.draw_series((0..nb).map(|b| {
        Rectangle::new(
            [(b as f64 * bin + 0.02, good[b] as f64), ((b + 1) as f64 * bin - 0.02, (good[b] + bad[b]) as f64)],
            DOWN.filled(),
        )
    }))
    .map_err(e2s)?
    .label("wrong class")
    .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], DOWN.filled()));
    if let Some(m) = d.median_latency_s {
        h.draw_series(LineSeries::new(vec![(m, 0.0), (m, ymax)], INK.stroke_width(2)))
            .map_err(e2s)?
            .label(format!("median {m:.2} s"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], INK.stroke_width(2)));
    }
    h.configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(INK)
        .label_font(font(16.0))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e2s)?;
    Ok(())
}

fn draw_loop_panel<DB: DrawingBackend>(area: &Area<DB>, r: &BciReport, span: (f64, f64), caption: &str) -> DrawResult {
    let classes = r.evaluation.classes;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, run) in &r.runs {
        for name in ["q_ref", r.coordinate.as_str()] {
            if let Some(c) = run.column(name) {
                for v in c {
                    lo = lo.min(*v);
                    hi = hi.max(*v);
                }
            }
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = 0.1 * (hi - lo).max(0.1);
    let (y0, y1) = (lo - pad, hi + pad);
    let mut c = ChartBuilder::on(area)
        .caption(caption, font(22.0))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(span.0..span.1, y0..y1)
        .map_err(e2s)?;
    c.configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .x_desc("time (s)")
        .y_desc(format!("{} (rad)", r.coordinate))
        .label_style(font(16.0))
        .axis_desc_style(font(17.0))
        .draw()
        .map_err(e2s)?;
    // cue shading
    for cue in r.cues.iter().filter(|c| c.onset_s < span.1 && c.onset_s + c.duration_s > span.0) {
        let col = class_colour(cue.code, classes);
        c.draw_series(std::iter::once(Rectangle::new(
            [(cue.onset_s.max(span.0), y0), ((cue.onset_s + cue.duration_s).min(span.1), y1)],
            col.mix(0.18).filled(),
        )))
        .map_err(e2s)?;
    }
    let series = |run: &RunResult, name: &str| -> Vec<(f64, f64)> {
        run.column(name).map_or_else(Vec::new, |v| decimate(run.time_s(), v, span, 2000))
    };
    if let Some((_, first)) = r.runs.first() {
        c.draw_series(LineSeries::new(series(first, "q_ref"), INK.stroke_width(3)))
            .map_err(e2s)?
            .label("decoded reference q_ref")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], INK.stroke_width(3)));
    }
    for (label, run) in &r.runs {
        let col = if label.contains("unassisted") { UNASSISTED } else { ASSISTED };
        c.draw_series(LineSeries::new(series(run, &r.coordinate), col.stroke_width(2)))
            .map_err(e2s)?
            .label(format!("arm, {label}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], col.stroke_width(2)));
    }
    // detections
    for o in
        r.detections.outcomes.iter().filter(|o| o.detection.detected_s >= span.0 && o.detection.detected_s <= span.1)
    {
        let col = class_colour(o.detection.class, classes);
        c.draw_series(std::iter::once(TriangleMarker::new((o.detection.detected_s, y1 - 0.4 * pad), 9, col.filled())))
            .map_err(e2s)?;
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(INK)
        .label_font(font(15.0))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e2s)?;
    Ok(())
}

fn draw_loop<DB: DrawingBackend>(root: &Area<DB>, r: &BciReport) -> DrawResult {
    root.fill(&WHITE).map_err(e2s)?;
    let (title, body) = root.split_vertically(80);
    title
        .draw_text(
            "The arm following the EEG: decoded reference and elbow angle, suit on and off (cues shaded: orange down, green up; ▲ detections)",
            &bold(24.0),
            (30, 25),
        )
        .map_err(e2s)?;
    let end = r.runs.first().and_then(|(_, run)| run.time_s().last().copied()).unwrap_or(1.0);
    let rows = body.split_evenly((3, 1));
    draw_loop_panel(&rows[0], r, (0.0, end), "Decoded reference and elbow angle")?;
    let coord = r.coordinate.clone();
    draw_runs_panel(&rows[1], r, (0.0, end), "Tracking error q − q_ref", "error (mrad)", &|run| match (
        run.column(&coord),
        run.column("q_ref"),
    ) {
        (Some(q), Some(q_ref)) => q.iter().zip(q_ref).map(|(a, b)| 1e3 * (a - b)).collect(),
        _ => Vec::new(),
    })?;
    draw_runs_panel(
        &rows[2],
        r,
        (0.0, end),
        "Muscle moment τ_ID − A (what the muscles supply)",
        "elbow moment (N·m)",
        &|run| run.column("muscle_moment").map_or_else(Vec::new, <[f64]>::to_vec),
    )?;
    Ok(())
}

/// At most about `2·buckets` points of `(t, v)` within `span`: each bucket's first, min and max
/// (so spikes survive), in time order.
fn decimate(t: &[f64], v: &[f64], span: (f64, f64), buckets: usize) -> Vec<(f64, f64)> {
    let idx: Vec<usize> = (0..t.len().min(v.len())).filter(|&i| t[i] >= span.0 && t[i] <= span.1).collect();
    if idx.len() <= 2 * buckets {
        return idx.iter().map(|&i| (t[i], v[i])).collect();
    }
    let per = idx.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in idx.chunks(per) {
        let (mut lo, mut hi) = (chunk[0], chunk[0]);
        for &i in chunk {
            if v[i] < v[lo] {
                lo = i;
            }
            if v[i] > v[hi] {
                hi = i;
            }
        }
        let (a, b) = if lo < hi { (lo, hi) } else { (hi, lo) };
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
    }
    out
}

/// A time-series panel of one column per run (assisted blue, unassisted grey), optionally
/// transformed.
fn draw_runs_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    r: &BciReport,
    span: (f64, f64),
    caption: &str,
    y_desc: &str,
    value: &dyn Fn(&RunResult) -> Vec<f64>,
) -> DrawResult {
    let data: Vec<(String, Vec<(f64, f64)>)> =
        r.runs.iter().map(|(l, run)| (l.clone(), decimate(run.time_s(), &value(run), span, 2000))).collect();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, d) in &data {
        for (_, v) in d {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if !lo.is_finite() || hi <= lo {
        (lo, hi) = (lo.min(0.0), lo.max(0.0) + 1.0);
    }
    let pad = 0.08 * (hi - lo);
    let mut c = ChartBuilder::on(area)
        .caption(caption, font(20.0))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(span.0..span.1, (lo - pad)..(hi + pad))
        .map_err(e2s)?;
    c.configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style(font(15.0))
        .axis_desc_style(font(16.0))
        .draw()
        .map_err(e2s)?;
    for (label, d) in data.into_iter().rev() {
        let col = if label.contains("unassisted") { UNASSISTED } else { ASSISTED };
        c.draw_series(LineSeries::new(d, col.stroke_width(2)))
            .map_err(e2s)?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], col.stroke_width(2)));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(INK)
        .label_font(font(15.0))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e2s)?;
    Ok(())
}

/// Renders one figure to `<stem>.png` and `<stem>.svg` in `dir`.
fn render(
    dir: &Path,
    stem: &str,
    draw: &dyn Fn(&Area<BitMapBackend>) -> DrawResult,
    draw_svg: &dyn Fn(&Area<SVGBackend>) -> DrawResult,
) -> Result<Vec<PathBuf>, ReportError> {
    let plot_err = |message: String| ReportError::Plot { figure: stem.to_string(), message };
    let png = dir.join(format!("{stem}.png"));
    let tmp = dir.join(format!(".{stem}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        let res = draw(&root).and_then(|_| root.present().map_err(e2s));
        if let Err(m) = res {
            let _ = std::fs::remove_file(&tmp);
            return Err(plot_err(m));
        }
    }
    std::fs::rename(&tmp, &png).map_err(|e| ReportError::Io { path: png.clone(), action: "renaming", source: e })?;
    let mut svg_text = String::new();
    {
        let root = SVGBackend::with_string(&mut svg_text, SIZE).into_drawing_area();
        draw_svg(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    exo_osim::write_text_atomic(&svg, &svg_text)?;
    Ok(vec![png, svg])
}

/// The tracking of the decoded reference by one run: (RMS, max) of q − q_ref, rad.
pub fn tracking_of(run: &RunResult, coordinate: &str) -> (f64, f64) {
    match (run.column("q_ref"), run.column(coordinate)) {
        (Some(r), Some(q)) if !r.is_empty() => {
            let e: Vec<f64> = r.iter().zip(q).map(|(a, b)| b - a).collect();
            (
                (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt(),
                e.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            )
        }
        _ => (f64::NAN, f64::NAN),
    }
}

fn num(v: f64) -> String {
    if v.is_finite() { format_number(v) } else { "null".into() }
}

/// The report's numbers as JSON.
pub fn bci_summary_json(r: &BciReport) -> String {
    let ev = &r.evaluation;
    let d = &r.detections;
    let mut j = String::from("{\n");
    let _ = writeln!(j, "  \"accuracy\": {},", num(ev.accuracy));
    let _ = writeln!(j, "  \"kappa\": {},", ev.kappa.map_or("null".into(), num));
    let _ = writeln!(j, "  \"folds\": [{}],", ev.folds.iter().map(|f| num(*f)).collect::<Vec<_>>().join(", "));
    let _ = writeln!(j, "  \"chance_upper_95\": {},", num(ev.chance_upper_95));
    let _ = writeln!(j, "  \"n_trials\": {},", ev.trials.len());
    let _ = writeln!(
        j,
        "  \"confusion\": [[{}, {}], [{}, {}]],",
        ev.confusion[0][0], ev.confusion[0][1], ev.confusion[1][0], ev.confusion[1][1]
    );
    let _ = writeln!(j, "  \"detections\": {},", d.outcomes.len());
    let _ = writeln!(j, "  \"detections_after_cues\": {},", d.n_after_cue);
    let _ = writeln!(j, "  \"detections_correct\": {},", d.n_correct);
    let _ = writeln!(j, "  \"detections_elsewhere\": {},", d.n_elsewhere);
    let _ = writeln!(j, "  \"cues_detected\": {},", d.n_cues_detected);
    let _ = writeln!(j, "  \"median_latency_s\": {},", d.median_latency_s.map_or("null".into(), num));
    j.push_str("  \"runs\": [");
    for (i, (label, run)) in r.runs.iter().enumerate() {
        let (rms, max) = tracking_of(run, &r.coordinate);
        let _ = write!(
            j,
            "{}\n    {{\"label\": \"{label}\", \"tracking_rms_rad\": {}, \"tracking_max_rad\": {}, \"flexor_activation_rms\": {}, \"muscle_moment_rms_n_m\": {}, \"metabolic_energy_j\": {}, \"wall_s\": {}}}",
            if i > 0 { "," } else { "" },
            num(rms),
            num(max),
            num(run.rms("flexor_activation").unwrap_or(f64::NAN)),
            num(run.rms("muscle_moment").unwrap_or(f64::NAN)),
            num(run.integral("metabolic_rate").unwrap_or(f64::NAN)),
            num(run.summary.wall_s)
        );
    }
    j.push_str("\n  ]\n}\n");
    j
}

/// The report's numbers as Markdown.
pub fn bci_summary_markdown(r: &BciReport) -> String {
    let ev = &r.evaluation;
    let d = &r.detections;
    let mut m = format!("# Brain-computer interface\n\n{}\n\n", r.description);
    let _ = writeln!(
        m,
        "**Decoder (cross-validated):** accuracy {:.1} % ({} of {}), Cohen's κ {}, 95 % chance bound {:.1} % (an accuracy above it is better than chance at p < 0.05).",
        100.0 * ev.accuracy,
        ev.trials.iter().filter(|t| t.predicted == t.code).count(),
        ev.trials.len(),
        ev.kappa.map_or("–".into(), |k| format!("{k:.3}")),
        100.0 * ev.chance_upper_95
    );
    let _ = writeln!(m, "\n| fold | accuracy |\n|---|---|");
    for (i, f) in ev.folds.iter().enumerate() {
        let _ = writeln!(m, "| {i} | {:.1} % |", 100.0 * f);
    }
    let _ = writeln!(
        m,
        "\nConfusion (rows true, columns predicted; classes {} and {}): [[{}, {}], [{}, {}]].",
        exo_bci::epochs::code_name(ev.classes[0]),
        exo_bci::epochs::code_name(ev.classes[1]),
        ev.confusion[0][0],
        ev.confusion[0][1],
        ev.confusion[1][0],
        ev.confusion[1][1]
    );
    let _ = writeln!(
        m,
        "\n**Online detector:** {} detections; {} within 6.5 s after a cue ({} of {} cues detected), {} of them the cue's class; {} elsewhere. Median cue-to-detection latency {} s.",
        d.outcomes.len(),
        d.n_after_cue,
        d.n_cues_detected,
        r.cues.len(),
        d.n_correct,
        d.n_elsewhere,
        d.median_latency_s.map_or("–".into(), |l| format!("{l:.2}"))
    );
    let _ = writeln!(
        m,
        "\n**The loop following the decoded intention:**\n\n| run | tracking RMS (mrad) | max (mrad) | flexor activation RMS | muscle moment RMS (N·m) | metabolic energy (J) | wall (s) |\n|---|---|---|---|---|---|---|"
    );
    for (label, run) in &r.runs {
        let (rms, max) = tracking_of(run, &r.coordinate);
        let _ = writeln!(
            m,
            "| {label} | {:.3} | {:.3} | {:.4} | {:.3} | {:.1} | {:.2} |",
            rms * 1e3,
            max * 1e3,
            run.rms("flexor_activation").unwrap_or(f64::NAN),
            run.rms("muscle_moment").unwrap_or(f64::NAN),
            run.integral("metabolic_rate").unwrap_or(f64::NAN),
            run.summary.wall_s
        );
    }
    m.push_str("\nFigures: `bci_erd_maps.png`, `bci_decoder.png`, `bci_loop.png` (and `.svg`).\n");
    m
}

/// Writes the BCI figures and summaries into `dir` (which must exist); returns the files.
pub fn write_bci_report(r: &BciReport, dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    fonts()?;
    let mut files = Vec::new();
    files.extend(render(dir, "bci_erd_maps", &|a| draw_erd_maps(a, r), &|a| draw_erd_maps(a, r))?);
    files.extend(render(dir, "bci_decoder", &|a| draw_decoder(a, r), &|a| draw_decoder(a, r))?);
    files.extend(render(dir, "bci_loop", &|a| draw_loop(a, r), &|a| draw_loop(a, r))?);
    let json = dir.join("bci_summary.json");
    exo_osim::write_text_atomic(&json, &bci_summary_json(r))?;
    let md = dir.join("bci_summary.md");
    exo_osim::write_text_atomic(&md, &bci_summary_markdown(r))?;
    files.push(json);
    files.push(md);
    Ok(files)
}
