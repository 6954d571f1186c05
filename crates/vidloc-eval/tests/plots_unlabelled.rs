//! Without a font (none is registered in this test process) every figure is still drawn: text is
//! left out rather than failing. Any attempt to draw text here would error with "font unavailable".

mod common;

#[test]
fn figures_are_drawn_without_any_font() {
    let dir = tempfile::tempdir().unwrap();
    common::draw_everything(dir.path(), &vidloc_eval::plots::PlotStyle { labels: false });
}
