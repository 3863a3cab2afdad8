//! The report's figures, drawn with plotters to PNG (1600 x 1000 px) and SVG from the same
//! description: `draw.rs` has the drawing primitives, `build.rs` turns the study's figure specs
//! into figures (the paper's study draws its Figures 3-7).
//!
//! Conventions in every figure: the baseline runs dark grey, the treatment runs blue; a factor's
//! levels by line style (the paper's loads: 0 kg solid, 2 kg dashed, 5 kg dotted); one legend
//! strip under the title, never over the data.

mod build;
mod draw;

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use exo_sim::study::{FigureSpec, StudyResults};

use crate::ReportError;
use draw::{SIZE, draw_figure, err, register_fonts};

/// One rendered figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// File stem, e.g. `fig3_reference`.
    pub stem: String,
    /// Title drawn on the figure.
    pub title: String,
    /// Caption for the HTML page (what is shown, how to read it).
    pub caption: String,
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
}

fn tmp_with_ext(path: &Path, ext: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("figure");
    path.with_file_name(format!(".{stem}.tmp.{ext}"))
}

/// Supersampling factor of the PNG: drawn at this scale, then box-filtered down (anti-aliasing;
/// plotters' bitmap backend draws aliased lines).
const SUPERSAMPLE: u32 = 2;

/// Box-filter an RGB buffer of (w f, h f) pixels down by the integer factor f.
fn downsample(src: &[u8], (w, h): (u32, u32), f: u32) -> Vec<u8> {
    let (w, h, f) = (w as usize, h as usize, f as usize);
    let sw = w * f;
    let mut out = vec![0u8; w * h * 3];
    let n = (f * f) as u32;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut acc = 0u32;
                for dy in 0..f {
                    let row = (y * f + dy) * sw;
                    for dx in 0..f {
                        acc += u32::from(src[(row + x * f + dx) * 3 + c]);
                    }
                }
                out[(y * w + x) * 3 + c] = ((acc + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Draw one figure to `<stem>.png` (rendered to a temporary PNG, then renamed) and `<stem>.svg`.
fn render_one(r: &StudyResults, spec: &FigureSpec, out_dir: &Path) -> Result<FigureFile, ReportError> {
    let stem = spec.file.as_str();
    let fig = build::build(r, spec);
    let plot_err = |message: String| ReportError::Plot { figure: stem.to_string(), message };
    let png = out_dir.join(format!("{stem}.png"));
    let tmp = tmp_with_ext(&png, "png");
    let big = (SIZE.0 * SUPERSAMPLE, SIZE.1 * SUPERSAMPLE);
    let mut buf = vec![255u8; (big.0 * big.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, big).into_drawing_area();
        draw_figure(&root, &fig, SUPERSAMPLE as f64).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let small = downsample(&buf, SIZE, SUPERSAMPLE);
    let res = (|| -> Result<(), String> {
        let mut backend = BitMapBackend::new(&tmp, SIZE);
        backend.blit_bitmap((0, 0), SIZE, &small).map_err(err)?;
        backend.present().map_err(err)
    })();
    if let Err(m) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(plot_err(m));
    }
    std::fs::rename(&tmp, &png).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ReportError::Io { path: png.clone(), action: "renaming", source: e }
    })?;
    let mut svg_text = String::new();
    {
        let root = SVGBackend::with_string(&mut svg_text, SIZE).into_drawing_area();
        draw_figure(&root, &fig, 1.0).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let svg = out_dir.join(format!("{stem}.svg"));
    exo_osim::write_text_atomic(&svg, &svg_text)?;
    Ok(FigureFile { stem: stem.to_string(), title: fig.title, caption: spec.caption.clone(), png, svg })
}

/// Draws every figure of the study's spec into `out_dir` as PNG and SVG.
pub fn render_figures(results: &StudyResults, out_dir: &Path) -> Result<Vec<FigureFile>, ReportError> {
    register_fonts()?;
    results.spec.figures.iter().map(|f| render_one(results, f, out_dir)).collect()
}
