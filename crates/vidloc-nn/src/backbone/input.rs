//! Turning decoded images into backbone input tensors. Both pretrained weight sets expect RGB in
//! [-1, 1]; keeping the conversion here means training, prediction and the classification test
//! agree on it.

use burn::tensor::{Device, Tensor, TensorData};

/// `pixel / 127.5 - 1`: maps 0..=255 to [-1, 1].
pub fn rgb_u8_to_unit_range(value: u8) -> f32 {
    f32::from(value) / 127.5 - 1.0
}

/// Interleaved `HWC` RGB bytes → a `[1, 3, height, width]` tensor in [-1, 1].
///
/// # Panics
/// If `rgb.len() != width * height * 3` (a caller bug, not bad input).
pub fn rgb_hwc_to_tensor(rgb: &[u8], width: usize, height: usize, device: &Device) -> Tensor<4> {
    assert_eq!(
        rgb.len(),
        width * height * 3,
        "RGB buffer does not match {width}x{height}"
    );
    let plane = width * height;
    let mut chw = vec![0.0f32; 3 * plane];
    for (i, px) in rgb.chunks_exact(3).enumerate() {
        for c in 0..3 {
            chw[c * plane + i] = rgb_u8_to_unit_range(px[c]);
        }
    }
    Tensor::from_data(TensorData::new(chw, [1, 3, height, width]), device)
}
