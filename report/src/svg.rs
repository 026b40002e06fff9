//! The charts' SVG writer: a plotters drawing backend that writes each element into one
//! `String` with `push_str` and fast integer and float writers, where plotters' own
//! `SVGBackend` builds every attribute through `format!` (about 2 M instructions of a
//! chart's 600 grid lines and ticks). It writes the same text, element for element and
//! attribute for attribute, so the picture and everything that reads the files back (the
//! tests' SVG readers, the PNG rendering) are unchanged.

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};
use std::convert::Infallible;

/// A chart of `size` SVG units written into `out`, closed by `present`.
pub struct SvgWriter<'a> {
    out: &'a mut String,
    size: (u32, u32),
    closed: bool,
}

type Drawn = Result<(), DrawingErrorKind<Infallible>>;

impl<'a> SvgWriter<'a> {
    /// Starts the SVG text of a `size` chart in `out`.
    pub fn new(out: &'a mut String, size: (u32, u32)) -> Self {
        let mut writer = SvgWriter {
            out,
            size,
            closed: false,
        };
        writer.open("svg");
        writer.int("width", size.0 as i64);
        writer.int("height", size.1 as i64);
        writer.name("viewBox");
        writer.out.push_str("0 0 ");
        push_int(writer.out, size.0 as i64);
        writer.out.push(' ');
        push_int(writer.out, size.1 as i64);
        writer.out.push('"');
        writer.attribute("xmlns", "http://www.w3.org/2000/svg");
        writer.out.push_str(">\n");
        writer
    }

    fn open(&mut self, tag: &str) {
        self.out.push('<');
        self.out.push_str(tag);
    }

    /// Opens `tag` unless `colour` is wholly transparent, where plotters' SVG draws
    /// nothing; whether it opened it.
    fn start(&mut self, tag: &str, colour: BackendColor) -> bool {
        if colour.alpha == 0.0 {
            return false;
        }
        self.open(tag);
        true
    }

    /// ` name="value"`, the value escaped.
    fn attribute(&mut self, name: &str, value: &str) {
        self.name(name);
        escape(self.out, value);
        self.out.push('"');
    }

    fn name(&mut self, name: &str) {
        self.out.push(' ');
        self.out.push_str(name);
        self.out.push_str("=\"");
    }

    fn int(&mut self, name: &str, value: i64) {
        self.name(name);
        push_int(self.out, value);
        self.out.push('"');
    }

    fn opacity(&mut self, colour: BackendColor) {
        self.name("opacity");
        push_shortest(self.out, colour.alpha);
        self.out.push('"');
    }

    fn colour(&mut self, name: &str, colour: BackendColor) {
        self.name(name);
        push_colour(self.out, colour);
        self.out.push('"');
    }

    fn points(&mut self, path: impl IntoIterator<Item = BackendCoord>) {
        self.name("points");
        for (x, y) in path {
            push_int(self.out, x.into());
            self.out.push(',');
            push_int(self.out, y.into());
            self.out.push(' ');
        }
        self.out.push('"');
    }

    /// The opacity, then `colour` as the fill or the stroke and none as the other.
    fn paint(&mut self, colour: BackendColor, fill: bool) {
        self.opacity(colour);
        if fill {
            self.colour("fill", colour);
            self.attribute("stroke", "none");
        } else {
            self.attribute("fill", "none");
            self.colour("stroke", colour);
        }
    }

    fn close(&mut self) {
        self.out.push_str("/>\n");
    }
}

impl DrawingBackend for SvgWriter<'_> {
    type ErrorType = Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Drawn {
        Ok(())
    }

    fn present(&mut self) -> Drawn {
        if !self.closed {
            self.out.push_str("</svg>\n");
            self.closed = true;
        }
        Ok(())
    }

    fn draw_pixel(&mut self, (x, y): BackendCoord, colour: BackendColor) -> Drawn {
        if !self.start("rect", colour) {
            return Ok(());
        }
        self.int("x", x.into());
        self.int("y", y.into());
        self.attribute("width", "1");
        self.attribute("height", "1");
        self.attribute("stroke", "none");
        self.opacity(colour);
        self.colour("fill", colour);
        self.close();
        Ok(())
    }

    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, s: &S) -> Drawn {
        if !self.start("line", s.color()) {
            return Ok(());
        }
        self.opacity(s.color());
        self.colour("stroke", s.color());
        self.int("stroke-width", s.stroke_width().into());
        self.int("x1", from.0.into());
        self.int("y1", from.1.into());
        self.int("x2", to.0.into());
        self.int("y2", to.1.into());
        self.close();
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Drawn {
        if !self.start("rect", s.color()) {
            return Ok(());
        }
        self.int("x", upper_left.0.into());
        self.int("y", upper_left.1.into());
        self.int("width", i64::from(bottom_right.0) - i64::from(upper_left.0));
        self.int(
            "height",
            i64::from(bottom_right.1) - i64::from(upper_left.1),
        );
        self.paint(s.color(), fill);
        self.close();
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Drawn {
        if !self.start("polyline", s.color()) {
            return Ok(());
        }
        self.attribute("fill", "none");
        self.opacity(s.color());
        self.colour("stroke", s.color());
        self.int("stroke-width", s.stroke_width().into());
        self.points(path);
        self.close();
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Drawn {
        if !self.start("polygon", s.color()) {
            return Ok(());
        }
        self.opacity(s.color());
        self.colour("fill", s.color());
        self.points(path);
        self.close();
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        (x, y): BackendCoord,
        radius: u32,
        s: &S,
        fill: bool,
    ) -> Drawn {
        if !self.start("circle", s.color()) {
            return Ok(());
        }
        self.int("cx", x.into());
        self.int("cy", y.into());
        self.int("r", radius.into());
        self.paint(s.color(), fill);
        self.int("stroke-width", s.stroke_width().into());
        self.close();
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(&mut self, text: &str, s: &S, (x, y): BackendCoord) -> Drawn {
        let colour = s.color();
        if !self.start("text", colour) {
            return Ok(());
        }
        self.int("x", x.into());
        self.int("y", y.into());
        self.attribute("dy", dy(s.anchor().v_pos));
        self.attribute("text-anchor", anchor(s.anchor().h_pos));
        self.attribute("font-family", s.family().as_str());
        self.name("font-size");
        push_shortest(self.out, s.size() / 1.24);
        self.out.push('"');
        self.opacity(colour);
        self.colour("fill", colour);
        match s.style() {
            FontStyle::Normal => {}
            FontStyle::Bold => self.attribute("font-weight", "bold"),
            other => self.attribute("font-style", other.as_str()),
        }
        self.rotation(s.transform(), (x, y));
        self.out.push_str(">\n");
        escape(self.out, text);
        self.out.push_str("\n</text>\n");
        Ok(())
    }
}

impl SvgWriter<'_> {
    /// ` transform="rotate(A, x, y)"` of a turned text at `(x, y)`; nothing for upright.
    fn rotation(&mut self, transform: FontTransform, (x, y): BackendCoord) {
        let degrees = match transform {
            FontTransform::Rotate90 => "90",
            FontTransform::Rotate180 => "180",
            FontTransform::Rotate270 => "270",
            FontTransform::None => return,
        };
        self.name("transform");
        self.out.push_str("rotate(");
        self.out.push_str(degrees);
        self.out.push_str(", ");
        push_int(self.out, x.into());
        self.out.push_str(", ");
        push_int(self.out, y.into());
        self.out.push_str(")\"");
    }
}

fn dy(v: VPos) -> &'static str {
    match v {
        VPos::Top => "0.76em",
        VPos::Center => "0.5ex",
        VPos::Bottom => "-0.5ex",
    }
}

fn anchor(h: HPos) -> &'static str {
    match h {
        HPos::Left => "start",
        HPos::Right => "end",
        HPos::Center => "middle",
    }
}

/// `text` with `<`, `>`, `&`, `"` and `'` as XML entities.
fn escape(out: &mut String, text: &str) {
    let mut rest = text;
    while let Some(at) = rest.find(['<', '>', '&', '"', '\'']) {
        out.push_str(&rest[..at]);
        out.push_str(match rest.as_bytes()[at] {
            b'<' => "&lt;",
            b'>' => "&gt;",
            b'&' => "&amp;",
            b'"' => "&quot;",
            _ => "&apos;",
        });
        rest = &rest[at + 1..];
    }
    out.push_str(rest);
}

fn push_int(out: &mut String, value: i64) {
    out.push_str(itoa::Buffer::new().format(value));
}

/// `#RRGGBB` in capitals.
fn push_colour(out: &mut String, colour: BackendColor) {
    const HEX: &[u8; 16] = b"0123456789ABCDEF";
    out.push('#');
    let (r, g, b) = colour.rgb;
    for c in [r, g, b] {
        out.push(char::from(HEX[usize::from(c >> 4)]));
        out.push(char::from(HEX[usize::from(c & 15)]));
    }
}

/// `x` as Rust's `Display` writes it (the shortest digits that read back as `x`, no
/// exponent, no `.0` on a whole number): the opacities and font sizes.
fn push_shortest(out: &mut String, x: f64) {
    let mut buffer = zmij::Buffer::new();
    let shown = buffer.format(x);
    if shown.contains(['e', 'E']) || !x.is_finite() {
        use std::fmt::Write as _;
        let _ = write!(out, "{x}");
    } else {
        out.push_str(shown.strip_suffix(".0").unwrap_or(shown));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rust's `Display`, which plotters' SVG backend writes, for the values the charts
    /// write and the awkward ones.
    #[test]
    fn floats_are_written_as_display_writes_them() {
        for x in [
            1.0,
            0.1,
            0.2,
            0.18,
            0.5,
            0.8,
            20.0 / 1.24,
            12.0 / 1.24,
            1e-7,
            123_456_789.0,
            1e22,
            -0.25,
            0.0,
        ] {
            let mut out = String::new();
            push_shortest(&mut out, x);
            assert_eq!(out, x.to_string(), "{x:e}");
        }
    }

    /// Every special character escaped as plotters escapes it, the rest kept.
    #[test]
    fn text_is_escaped_as_xml() {
        let mut out = String::new();
        escape(&mut out, "a<b>&\"c'·d");
        assert_eq!(out, "a&lt;b&gt;&amp;&quot;c&apos;·d");
    }
}
