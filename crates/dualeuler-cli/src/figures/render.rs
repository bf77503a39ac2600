//! Drawing a [`Figure`] into a PNG in memory: plotters' bitmap backend, text in DejaVu Sans
//! from the `dejavu` crate (registered with plotters' `ab_glyph` font support, so no system
//! font or font library is needed), the pixels encoded by the `png` crate.

use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::description::{Dash, Figure, Legend, Line, Panel};

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The embedded font was not accepted by the font rasteriser.
    #[error("the embedded font (DejaVu Sans) cannot be loaded")]
    Font,
    /// plotters failed to draw.
    #[error("drawing failed: {0}")]
    Draw(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The pixels could not be encoded.
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] png::EncodingError),
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// The family name the font is registered under.
const FONT: &str = "sans-serif";
const TITLE_PX: f64 = 22.0;
const CAPTION_PX: f64 = 20.0;
const LABEL_PX: f64 = 17.0;
const TICK_PX: f64 = 15.0;
const LEGEND_PX: f64 = 13.0;
/// Height of a line of label or legend text.
const LINE_PX: i32 = 20;
/// Room for the tick labels beside and below the axes.
const Y_TICKS_PX: i32 = 52;
const X_TICKS_PX: i32 = 30;
/// Length of a line's sample in a legend.
const SAMPLE_PX: i32 = 34;
const STROKE_PX: u32 = 2;
const GRID: RGBAColor = RGBAColor(0, 0, 0, 0.12);
const ZERO_LINE: RGBColor = RGBColor(150, 150, 150);

/// Registers the font once per process.
fn register_font() -> Result<(), RenderError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok { Ok(()) } else { Err(RenderError::Font) }
}

/// `figure` as a PNG (8-bit RGB, `figure.width` × `figure.height` pixels).
///
/// # Errors
///
/// [`RenderError`].
pub fn png(figure: &Figure) -> Result<Vec<u8>, RenderError> {
    register_font()?;
    let (width, height) = (figure.width, figure.height);
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    draw(figure, &mut pixels).map_err(|e| RenderError::Draw(Box::new(e)))?;
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.write_header()?.write_image_data(&pixels)?;
    Ok(out)
}

fn draw(figure: &Figure, pixels: &mut [u8]) -> Result<(), DrawError> {
    let root =
        BitMapBackend::with_buffer(pixels, (figure.width, figure.height)).into_drawing_area();
    root.fill(&WHITE)?;
    let body = root
        .titled(&figure.title, (FONT, TITLE_PX))?
        .margin(4, 0, 8, 8);
    let columns = figure.columns.max(1);
    let rows = figure.panels.len().div_ceil(columns);
    for (panel, cell) in figure.panels.iter().zip(body.split_evenly((rows, columns))) {
        draw_panel(panel, &cell)?;
    }
    root.present()
}

/// Tick labels as matplotlib prints them: no trailing zeros, a true minus sign.
fn tick(v: f64) -> String {
    let text = format!("{:.3}", v);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" => "0".into(),
        t => t.replace('-', "−"),
    }
}

fn draw_panel(panel: &Panel, cell: &Area) -> Result<(), DrawError> {
    let (axes, legend_below) = match panel.legend {
        Legend::Below { columns } => {
            let rows = panel.lines.len().div_ceil(columns.max(1)) as i32;
            let height = cell.dim_in_pixel().1 as i32 - rows * LINE_PX - 16;
            let (axes, legend) = cell.split_vertically(height);
            (axes, Some((legend, columns.max(1))))
        }
        Legend::None | Legend::UpperRight => (cell.clone(), None),
    };
    let ylabel: Vec<&str> = panel.ylabel.lines().collect();
    let x_area = X_TICKS_PX
        + if panel.xlabel.is_empty() {
            0
        } else {
            LINE_PX + 6
        };
    let mut builder = ChartBuilder::on(&axes);
    builder
        .margin_top(10)
        .margin_right(14)
        .x_label_area_size(x_area)
        .y_label_area_size(Y_TICKS_PX + ylabel.len() as i32 * LINE_PX + 4);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, (FONT, CAPTION_PX));
    }
    let [x0, x1] = panel.xlim;
    let [y0, y1] = panel.ylim;
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&panel.xlabel)
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, LABEL_PX))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .draw()?;
    let plot = chart.plotting_area().strip_coord_spec();
    let base = plot.get_base_pixel();
    let to_plot = |x: f64, y: f64| {
        let (px, py) = chart.backend_coord(&(x, y));
        (px - base.0, py - base.1)
    };
    if panel.zero_line && y0 < 0.0 && 0.0 < y1 {
        plot.draw(&PathElement::new(
            vec![to_plot(x0, 0.0), to_plot(x1, 0.0)],
            ZERO_LINE.stroke_width(1),
        ))?;
    }
    for line in &panel.lines {
        // a non-finite point ends one stroke and the next finite point starts another
        for run in line
            .points
            .split(|p| !p.iter().all(|v| v.is_finite()))
            .filter(|run| run.len() > 1)
        {
            let pixels = run.iter().map(|&[x, y]| to_plot(x, y)).collect();
            stroke(&plot, pixels, line)?;
        }
    }
    draw_ylabel(&axes, &plot, &ylabel)?;
    match (panel.legend, legend_below) {
        (Legend::UpperRight, _) => legend_inside(&plot, &panel.lines),
        (_, Some((area, columns))) => legend_in_columns(&area, &panel.lines, columns),
        _ => Ok(()),
    }
}

/// The y label beside the axes, its lines rotated and centred on the plot's height.
fn draw_ylabel(axes: &Area, plot: &Area, lines: &[&str]) -> Result<(), DrawError> {
    let centre =
        plot.get_base_pixel().1 - axes.get_base_pixel().1 + plot.dim_in_pixel().1 as i32 / 2;
    let style = TextStyle::from((FONT, LABEL_PX).into_font())
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (i, text) in lines.iter().enumerate() {
        axes.draw_text(text, &style, (4 + i as i32 * LINE_PX, centre))?;
    }
    Ok(())
}

/// Points per piece of a solid line. plotters fills a wide path as one polygon, so a curve
/// that crosses itself (Fig. 6's loops) would leave holes; short pieces cannot.
const SOLID_PIECE: usize = 16;

/// One line in its colour and dash, in pixel coordinates of `area`.
fn stroke(area: &Area, mut pixels: Vec<(i32, i32)>, line: &Line) -> Result<(), DrawError> {
    pixels.dedup();
    let [r, g, b] = line.colour;
    let style = RGBColor(r, g, b).stroke_width(STROKE_PX);
    match line.dash {
        Dash::Solid => {
            // consecutive pieces share their end points
            for start in (0..pixels.len().saturating_sub(1)).step_by(SOLID_PIECE - 1) {
                let end = (start + SOLID_PIECE).min(pixels.len());
                area.draw(&PathElement::new(pixels[start..end].to_vec(), style))?;
            }
            Ok(())
        }
        Dash::Dashed => area.draw(&DashedPathElement::new(pixels, 9, 5, style)),
        Dash::Dotted => area.draw(&DashedPathElement::new(pixels, 2, 4, style)),
    }
}

/// A legend entry: the line's sample, then its label, starting at `(x, y)` (vertical centre).
fn entry(area: &Area, (x, y): (i32, i32), line: &Line) -> Result<(), DrawError> {
    stroke(area, vec![(x, y), (x + SAMPLE_PX, y)], line)?;
    let style =
        TextStyle::from((FONT, LEGEND_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    area.draw_text(&line.label, &style, (x + SAMPLE_PX + 8, y))
}

fn entry_width(area: &Area, line: &Line) -> Result<i32, DrawError> {
    let font = TextStyle::from((FONT, LEGEND_PX).into_font());
    Ok(SAMPLE_PX + 8 + area.estimate_text_size(&line.label, &font)?.0 as i32)
}

/// A framed legend in the upper right corner of the plot.
fn legend_inside(plot: &Area, lines: &[Line]) -> Result<(), DrawError> {
    let mut width = 0;
    for line in lines {
        width = width.max(entry_width(plot, line)?);
    }
    let (w, pad) = (plot.dim_in_pixel().0 as i32, 8);
    let (x0, y0) = (w - width - 3 * pad, pad);
    let (x1, y1) = (w - pad, y0 + lines.len() as i32 * LINE_PX + pad);
    plot.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.filled()))?;
    plot.draw(&Rectangle::new(
        [(x0, y0), (x1, y1)],
        RGBColor(200, 200, 200),
    ))?;
    for (i, line) in lines.iter().enumerate() {
        let y = y0 + pad / 2 + LINE_PX / 2 + i as i32 * LINE_PX;
        entry(plot, (x0 + pad, y), line)?;
    }
    Ok(())
}

/// A legend in `columns` columns filled column by column, centred in `area`.
fn legend_in_columns(area: &Area, lines: &[Line], columns: usize) -> Result<(), DrawError> {
    let rows = lines.len().div_ceil(columns);
    let mut widths = vec![0; columns];
    for (i, line) in lines.iter().enumerate() {
        widths[i / rows] = widths[i / rows].max(entry_width(area, line)?);
    }
    let gap = 18;
    let total: i32 = widths.iter().sum::<i32>() + gap * (columns as i32 - 1);
    let mut x = (area.dim_in_pixel().0 as i32 - total) / 2;
    for (c, width) in widths.iter().enumerate() {
        for (r, line) in lines.iter().skip(c * rows).take(rows).enumerate() {
            entry(area, (x, 8 + LINE_PX / 2 + r as i32 * LINE_PX), line)?;
        }
        x += width + gap;
    }
    Ok(())
}
