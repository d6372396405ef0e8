//! Rich text for plot labels: `E_{tube} − E_{1p}` draws "tube" and "1p" as subscripts,
//! `x^{2}` a superscript (a single character may go without braces: `E_b`). Runs are
//! measured and drawn one after another, horizontally or rotated (a y-axis label).

use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontTransform;

/// Size of sub- and superscripts relative to the text.
const SCRIPT_SCALE: f64 = 0.72;
/// How far a subscript's top sits below the text's top, and a superscript's above it
/// (fractions of the text size).
const SUB_DROP: f64 = 0.42;
const SUP_RISE: f64 = 0.12;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Script {
    Normal,
    Sub,
    Sup,
}

/// Text split into runs of normal, sub- and superscript characters.
#[derive(Clone, Debug, PartialEq)]
pub struct Rich {
    runs: Vec<(String, Script)>,
}

impl Rich {
    pub fn parse(s: &str) -> Self {
        let mut runs: Vec<(String, Script)> = Vec::new();
        let mut chars = s.chars().peekable();
        let mut normal = String::new();
        while let Some(c) = chars.next() {
            let script = match c {
                '_' => Script::Sub,
                '^' => Script::Sup,
                c => {
                    normal.push(c);
                    continue;
                }
            };
            let run: String = match chars.peek() {
                Some('{') => {
                    chars.next();
                    chars.by_ref().take_while(|&c| c != '}').collect()
                }
                Some(_) => chars.next().into_iter().collect(),
                None => String::new(),
            };
            if !normal.is_empty() {
                runs.push((std::mem::take(&mut normal), Script::Normal));
            }
            runs.push((run, script));
        }
        if !normal.is_empty() {
            runs.push((normal, Script::Normal));
        }
        Self { runs }
    }

    /// The text without markup (for the SVG's plain-text consumers and for tests).
    #[cfg(test)]
    pub fn plain(&self) -> String {
        self.runs.iter().map(|(t, _)| t.as_str()).collect()
    }
}

fn font_size(script: Script, size: f64) -> f64 {
    match script {
        Script::Normal => size,
        _ => size * SCRIPT_SCALE,
    }
}

/// Width in pixels of `text` drawn at `size`.
pub fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &Rich,
    size: f64,
) -> f64 {
    text.runs
        .iter()
        .map(|(t, s)| {
            let font = ("sans-serif", font_size(*s, size))
                .into_font()
                .into_text_style(area);
            area.estimate_text_size(t, &font).map_or(0, |(w, _)| w) as f64
        })
        .sum()
}

/// Draw `text` at `size` from `pos`: the top-left corner of horizontal text, or the
/// bottom-left of text rotated to read upwards.
pub fn draw_rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &Rich,
    pos: (i32, i32),
    size: f64,
    rotated: bool,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let mut along = 0.0;
    for (t, s) in &text.runs {
        let fs = font_size(*s, size);
        let across = match s {
            Script::Normal => 0.0,
            Script::Sub => SUB_DROP * size,
            Script::Sup => -SUP_RISE * size,
        };
        let mut font = ("sans-serif", fs).into_font().color(&BLACK);
        let at = if rotated {
            font = font.transform(FontTransform::Rotate270);
            (pos.0 + across as i32, pos.1 - along as i32)
        } else {
            (pos.0 + along as i32, pos.1 + across as i32)
        };
        area.draw(&Text::new(t.clone(), at, font))
            .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
        let plain = ("sans-serif", fs).into_font().into_text_style(area);
        along += area.estimate_text_size(t, &plain).map_or(0, |(w, _)| w) as f64;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripts_are_parsed() {
        let r = Rich::parse("E_{tube} − E_1p^{2}");
        assert_eq!(r.plain(), "Etube − E1p2");
        let scripts: Vec<Script> = r.runs.iter().map(|(_, s)| *s).collect();
        use Script::*;
        assert_eq!(scripts, [Normal, Sub, Normal, Sub, Normal, Sup]);
    }
}
