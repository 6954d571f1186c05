//! Plain `f32` buffers in and out of burn-flex tensors, for the hand-written CPU kernels
//! ([`crate::lstm`]'s recurrence, the backbones' BatchNorm).

use burn::backend::flex::FlexTensor;
use burn::tensor::TensorData;

/// A contiguous f32 Flex tensor holding `values`.
pub fn flex<const D: usize>(values: Vec<f32>, shape: [usize; D]) -> FlexTensor {
    FlexTensor::from_data(TensorData::new(values, shape))
}

/// `tensor` itself when its elements are one contiguous run, else a contiguous copy.
pub fn contiguous(tensor: &FlexTensor) -> FlexTensor {
    if tensor.as_slice::<f32>().is_some() {
        tensor.clone()
    } else {
        tensor.to_contiguous()
    }
}

/// The elements of a contiguous f32 tensor, in row-major order.
pub fn f32s(tensor: &FlexTensor) -> &[f32] {
    tensor
        .as_slice::<f32>()
        .expect("the hand-written kernels only see contiguous f32 tensors")
}
