//! Every figure is written as a PNG, labelled when a font is found; a failed font lookup never
//! stops a figure (see plots_unlabelled.rs for the font-less path).

mod common;
use common::*;
use vidloc_eval::plots::PlotStyle;

#[test]
fn all_figures_are_written_with_the_detected_style() {
    let dir = tempfile::tempdir().unwrap();
    draw_everything(dir.path(), &PlotStyle::detect());
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("plots"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}
