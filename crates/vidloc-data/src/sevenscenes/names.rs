//! File and directory names of the 7-Scenes layout, shared by the reader and the writers.

/// `seq-NN` for sequence number `n` (two digits at least, as in 7-Scenes).
pub fn sequence_dir_name(n: u32) -> String {
    format!("seq-{n:02}")
}

/// `frame-NNNNNN.pose.txt`.
pub fn pose_file_name(index: usize) -> String {
    format!("frame-{index:06}.pose.txt")
}

/// `frame-NNNNNN.color.png` (the writers always write PNG; the reader also accepts `.color.jpg`).
pub fn color_file_name(index: usize) -> String {
    format!("frame-{index:06}.color.png")
}

/// `frame-NNNNNN.depth.png`.
pub fn depth_file_name(index: usize) -> String {
    format!("frame-{index:06}.depth.png")
}

/// What a file in a sequence directory holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FrameFile {
    ColorPng,
    ColorJpg,
    Depth,
    Pose,
}

/// Parses `frame-NNNNNN.<kind>`; `None` for files that are not frame files.
pub(crate) fn parse_frame_file(name: &str) -> Option<(usize, FrameFile)> {
    let rest = name.strip_prefix("frame-")?;
    let (digits, suffix) = rest.split_once('.')?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let kind = match suffix {
        "color.png" => FrameFile::ColorPng,
        "color.jpg" | "color.jpeg" => FrameFile::ColorJpg,
        "depth.png" => FrameFile::Depth,
        "pose.txt" => FrameFile::Pose,
        _ => return None,
    };
    Some((digits.parse().ok()?, kind))
}

/// Parses a split-file entry `sequenceN` into `N`.
pub(crate) fn parse_split_entry(entry: &str) -> Option<u32> {
    let digits = entry.strip_prefix("sequence")?;
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}
