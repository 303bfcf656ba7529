//! The embedded plot font.
//!
//! Invariant: plot text never depends on the fonts installed on the machine. A 24 KB subset of
//! DejaVu Sans (printable ASCII plus ° ² ³ µ · × α λ μ τ − – — …; Bitstream Vera licence, see
//! `assets/DejaVuSans-subset.LICENSE.txt`) is compiled in and registered with plotters' `ab_glyph`
//! text backend under the family names `sans-serif` and [`FONT_FAMILY`], once per process.
//! Characters outside the subset draw as the font's empty "missing" glyph.

use std::sync::OnceLock;

/// Family name of the embedded font (also registered as `sans-serif`).
pub const FONT_FAMILY: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the embedded font (idempotent); returns false if plotters refused the font bytes,
/// which would be a build defect, not an input problem.
pub(crate) fn ensure_font() -> bool {
    *REGISTERED.get_or_init(|| {
        use plotters::style::{register_font, FontStyle};
        let mut ok = true;
        for style in [FontStyle::Normal, FontStyle::Bold] {
            ok &= register_font(FONT_FAMILY, style, FONT_BYTES).is_ok();
        }
        ok
    })
}

/// Tick label for an axis value: the value rounded to 6 significant digits, printed in Rust's
/// shortest form ("50", "0.15", "0.00008"), so float noise never shows.
pub(crate) fn tick_label(v: &f64) -> String {
    let r: f64 = format!("{v:.5e}").parse().unwrap_or(*v);
    if r == 0.0 {
        "0".to_string()
    } else {
        format!("{r}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_hide_float_noise() {
        use super::tick_label;
        assert_eq!(tick_label(&50.0), "50");
        assert_eq!(tick_label(&(0.1 + 0.2)), "0.3");
        assert_eq!(tick_label(&8e-5), "0.00008");
        assert_eq!(tick_label(&-0.0), "0");
        assert_eq!(tick_label(&123456789.0), "123457000");
    }
}
