//! A PyTorch-style state dict read from disk (`.safetensors`, or a `torch.save` file in the zip
//! or legacy pickle format) and the bookkeeping that turns a load into one clear error: which
//! names the network needed but the file lacks, which file tensors went unused, and which shapes
//! disagree.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use burn::module::{Param, RunningState};
use burn::store::pytorch_reader::{DType as TorchDType, PytorchReader};
use burn::tensor::{Tensor, TensorData};

use super::error::{Mismatch, WeightsError};

/// One tensor of the file, as `f32` (non-float tensors such as `num_batches_tracked` keep only
/// their dtype name: nothing loads them).
#[derive(Debug, Clone)]
struct HostTensor {
    shape: Vec<usize>,
    data: Result<Vec<f32>, String>,
}

/// Name → tensor, plus what has been consumed and what went wrong so far.
#[derive(Debug)]
pub struct StateDict {
    path: PathBuf,
    tensors: BTreeMap<String, HostTensor>,
    used: BTreeSet<String>,
    mismatch: Mismatch,
    dtype_error: Option<WeightsError>,
}

fn read_error(path: &Path, message: impl std::fmt::Display) -> WeightsError {
    WeightsError::Read {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

fn f32s_from_bytes(bytes: &[u8], width: usize, convert: impl Fn(&[u8]) -> f32) -> Vec<f32> {
    bytes.chunks_exact(width).map(convert).collect()
}

fn bf16_to_f32(b: [u8; 2]) -> f32 {
    f32::from_bits(u32::from(u16::from_le_bytes(b)) << 16)
}

impl StateDict {
    /// Reads every tensor of `path`. The format is detected from the content: safetensors
    /// (8-byte header length then `{`), otherwise a PyTorch checkpoint (zip or legacy pickle).
    pub fn open(path: &Path) -> Result<StateDict, WeightsError> {
        let bytes = std::fs::read(path).map_err(|e| read_error(path, e))?;
        let tensors = if bytes.len() > 8 && bytes[8] == b'{' {
            Self::read_safetensors(path, &bytes)?
        } else {
            drop(bytes);
            Self::read_pytorch(path)?
        };
        Ok(Self::from_tensors(path, tensors))
    }

    fn from_tensors(path: &Path, tensors: BTreeMap<String, HostTensor>) -> StateDict {
        StateDict {
            path: path.to_path_buf(),
            tensors,
            used: BTreeSet::new(),
            mismatch: Mismatch::default(),
            dtype_error: None,
        }
    }

    fn read_safetensors(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, HostTensor>, WeightsError> {
        use safetensors::Dtype;
        let file = safetensors::SafeTensors::deserialize(bytes).map_err(|e| read_error(path, e))?;
        let mut out = BTreeMap::new();
        for (name, view) in file.iter() {
            let raw = view.data();
            let data = match view.dtype() {
                Dtype::F32 => Ok(f32s_from_bytes(raw, 4, |b| {
                    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
                })),
                Dtype::F64 => Ok(f32s_from_bytes(raw, 8, |b| {
                    f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
                })),
                Dtype::BF16 => Ok(f32s_from_bytes(raw, 2, |b| bf16_to_f32([b[0], b[1]]))),
                other => Err(format!("{other:?}")),
            };
            out.insert(
                name.to_string(),
                HostTensor {
                    shape: view.shape().to_vec(),
                    data,
                },
            );
        }
        Ok(out)
    }

    fn read_pytorch(path: &Path) -> Result<BTreeMap<String, HostTensor>, WeightsError> {
        let reader = PytorchReader::new(path).map_err(|e| read_error(path, e))?;
        let mut out = BTreeMap::new();
        for (name, tensor) in reader.into_tensors() {
            let shape = tensor.shape().to_vec();
            let dtype = tensor.dtype();
            let data = match dtype {
                TorchDType::F32 | TorchDType::F64 | TorchDType::BF16 => {
                    let raw = tensor.read().map_err(|e| read_error(path, e))?;
                    Ok(match dtype {
                        TorchDType::F32 => {
                            f32s_from_bytes(&raw, 4, |b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                        }
                        TorchDType::F64 => f32s_from_bytes(&raw, 8, |b| {
                            f64::from_ne_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
                        }),
                        _ => f32s_from_bytes(&raw, 2, |b| {
                            f32::from_bits(u32::from(u16::from_ne_bytes([b[0], b[1]])) << 16)
                        }),
                    })
                }
                other => Err(format!("{other:?}")),
            };
            out.insert(name, HostTensor { shape, data });
        }
        Ok(out)
    }

    /// The file this state dict came from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// All tensor names in the file, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.tensors.keys().map(String::as_str)
    }

    /// Shape of a tensor in the file.
    pub fn shape(&self, name: &str) -> Option<&[usize]> {
        self.tensors.get(name).map(|t| t.shape.as_slice())
    }

    /// Takes `name` if it exists with `expected` shape; otherwise records why not and returns
    /// `None`. `adapt_input_channels` accepts a `[out, 3, k, k]` RGB filter bank for a network
    /// whose first layer has 1 or 4 input channels: the depth channel's filters become the mean
    /// of the RGB filters (RGB-D keeps RGB and appends that mean).
    fn take(&mut self, name: &str, expected: &[usize], adapt_input_channels: bool) -> Option<Vec<f32>> {
        let Some(tensor) = self.tensors.get(name) else {
            self.mismatch.missing.push(name.to_string());
            return None;
        };
        self.used.insert(name.to_string());
        let data = match &tensor.data {
            Ok(data) => data,
            Err(dtype) => {
                self.dtype_error.get_or_insert(WeightsError::Dtype {
                    path: self.path.clone(),
                    name: name.to_string(),
                    dtype: dtype.clone(),
                });
                return None;
            }
        };
        if tensor.shape == expected {
            return Some(data.clone());
        }
        let adaptable = adapt_input_channels
            && tensor.shape.len() == 4
            && expected.len() == 4
            && tensor.shape[1] == 3
            && matches!(expected[1], 1 | 4)
            && tensor.shape[0] == expected[0]
            && tensor.shape[2..] == expected[2..];
        if adaptable {
            return Some(adapt_rgb_filters(data, &tensor.shape, expected[1]));
        }
        self.mismatch.shapes.push(format!(
            "{name}: file {:?} vs network {:?}",
            tensor.shape, expected
        ));
        None
    }

    /// Loads a float parameter of the same shape (unchanged and recorded as a problem otherwise).
    pub fn param<const D: usize>(&mut self, name: &str, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        self.param_adapting(name, param, false)
    }

    /// [`param`](Self::param) for a first-layer filter bank that may need the RGB → RGB-D/depth
    /// adaptation.
    pub fn param_adapting<const D: usize>(
        &mut self,
        name: &str,
        param: Param<Tensor<D>>,
        adapt_input_channels: bool,
    ) -> Param<Tensor<D>> {
        let shape = param.lazy_shape().dims::<D>();
        match self.take(name, &shape, adapt_input_channels) {
            Some(data) => Param::from_data(TensorData::new(data, shape), &param.lazy_device()),
            None => param,
        }
    }

    /// Loads a running statistic (BatchNorm mean/var).
    pub fn running<const D: usize>(
        &mut self,
        name: &str,
        state: RunningState<Tensor<D>>,
    ) -> RunningState<Tensor<D>> {
        let current = state.value();
        let shape = current.dims();
        match self.take(name, &shape, false) {
            Some(data) => {
                RunningState::new(Tensor::from_data(TensorData::new(data, shape), &current.device()))
            }
            None => state,
        }
    }

    /// Loads a `[out, in]` PyTorch matrix into a burn `[in, out]` parameter.
    pub fn param_transposed(&mut self, name: &str, param: Param<Tensor<2>>) -> Param<Tensor<2>> {
        let [d_in, d_out] = param.lazy_shape().dims::<2>();
        match self.take(name, &[d_out, d_in], false) {
            Some(data) => {
                let mut t = vec![0.0f32; data.len()];
                for o in 0..d_out {
                    for i in 0..d_in {
                        t[i * d_out + o] = data[o * d_in + i];
                    }
                }
                Param::from_data(TensorData::new(t, [d_in, d_out]), &param.lazy_device())
            }
            None => param,
        }
    }

    /// Ends the load: an error if anything was missing, mismatched, or left unused (names for
    /// which `ignore` is true — classifier heads, `num_batches_tracked` — are allowed to be unused).
    pub fn finish(mut self, network: &str, ignore: impl Fn(&str) -> bool) -> Result<(), WeightsError> {
        if let Some(err) = self.dtype_error {
            return Err(err);
        }
        self.mismatch.unexpected = self
            .tensors
            .keys()
            .filter(|k| !self.used.contains(*k) && !ignore(k))
            .cloned()
            .collect();
        if self.mismatch.is_empty() {
            Ok(())
        } else {
            Err(WeightsError::Mismatch {
                path: self.path,
                network: network.to_string(),
                mismatch: self.mismatch,
            })
        }
    }
}

/// `[out, 3, kh, kw]` → `[out, c, kh, kw]` for `c` = 1 (mean of RGB) or 4 (RGB, then the mean).
fn adapt_rgb_filters(data: &[f32], shape: &[usize], channels: usize) -> Vec<f32> {
    let (out, plane) = (shape[0], shape[2] * shape[3]);
    let mut adapted = Vec::with_capacity(out * channels * plane);
    for o in 0..out {
        let filter = &data[o * 3 * plane..(o + 1) * 3 * plane];
        if channels == 4 {
            adapted.extend_from_slice(filter);
        }
        adapted.extend((0..plane).map(|p| (filter[p] + filter[plane + p] + filter[2 * plane + p]) / 3.0));
    }
    adapted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_filters_are_the_mean_of_rgb() {
        // 2 output filters, 1×2 kernels.
        let rgb = [
            1.0, 2.0, 3.0, 4.0, 5.0, 6.0, /* */ 0.0, 0.0, 3.0, 3.0, 6.0, 6.0,
        ];
        assert_eq!(
            adapt_rgb_filters(&rgb, &[2, 3, 1, 2], 1),
            vec![3.0, 4.0, 3.0, 3.0]
        );
        assert_eq!(
            adapt_rgb_filters(&rgb, &[2, 3, 1, 2], 4),
            vec![
                1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 3.0, 4.0, 0.0, 0.0, 3.0, 3.0, 6.0, 6.0, 3.0, 3.0
            ]
        );
    }
}
