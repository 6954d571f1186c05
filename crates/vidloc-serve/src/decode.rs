//! Image decoding off the inference worker. Decoding ran on the worker thread, so a 20000×20000
//! PNG (389 KB on the wire, 1.2 GB decoded) held it for seconds and stalled every session. Now a
//! frame is checked from its header first — format, media type, pixel count against
//! [`crate::Limits::max_pixels`], size against the model input — its decoded bytes are reserved
//! from the memory budget, and it is decoded on a blocking thread of a pool bounded by
//! [`crate::Limits::decode_threads`], while the worker keeps running other sessions' frames.
//!
//! [`decode_rgb`] is the one place the bytes become pixels, through vidloc-data's pixel-limited
//! decoder with the service's limit.

use std::io::Cursor;
use std::sync::Arc;

use axum::body::Bytes;
use axum::http::{HeaderMap, StatusCode, header};
use image::{ImageFormat, ImageReader};
use tokio::sync::Semaphore;
use vidloc_data::image::{DecodeError, DecodeLimits, RgbImage, rgb_from_bytes_limited};
use vidloc_data::lens::CameraLens;

use crate::errors::ApiError;
use crate::limits::{MemoryBudget, Reservation};

/// Media types a frame may be sent as (a missing `Content-Type` is accepted too).
const MEDIA_TYPES: [&str; 3] = ["image/png", "image/jpeg", "application/octet-stream"];

/// The bounded decoding pool and what a frame must satisfy.
#[derive(Debug, Clone)]
pub(crate) struct Decoder {
    permits: Arc<Semaphore>,
    max_pixels: u64,
    /// The model input, width × height: smaller frames are refused (422).
    min_size: (u32, u32),
    /// The training camera's lens: frames are undistorted here too, off the worker.
    lens: Option<CameraLens>,
}

/// A decoded frame and the budget its pixels hold.
pub(crate) struct Decoded {
    pub(crate) rgb: RgbImage,
    pub(crate) _reservation: Reservation,
}

/// 415 unless `Content-Type` is missing or one of [`MEDIA_TYPES`] (parameters ignored).
pub(crate) fn check_media_type(headers: &HeaderMap) -> Result<(), ApiError> {
    let Some(value) = headers.get(header::CONTENT_TYPE) else {
        return Ok(());
    };
    let given = value.to_str().unwrap_or("");
    let essence = given.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
    if MEDIA_TYPES.contains(&essence.as_str()) {
        Ok(())
    } else {
        Err(ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!(
                "Content-Type {:?} is not accepted; send {}",
                crate::errors::echo(given),
                MEDIA_TYPES.join(", ")
            ),
        ))
    }
}

/// The pixels of an encoded PNG or JPEG (the only decoding call of the service), under the
/// service's pixel limit (checked again from the header inside the decoder).
fn decode_rgb(bytes: &[u8], max_pixels: u64) -> Result<RgbImage, DecodeError> {
    rgb_from_bytes_limited(bytes, DecodeLimits { max_pixels })
}

impl Decoder {
    pub(crate) fn new(
        threads: usize,
        max_pixels: u64,
        min_size: (u32, u32),
        lens: Option<CameraLens>,
    ) -> Decoder {
        Decoder {
            permits: Arc::new(Semaphore::new(threads.max(1))),
            max_pixels,
            min_size,
            lens,
        }
    }

    /// Width and height from the image header, with the checks that need nothing else.
    fn dimensions(&self, bytes: &[u8]) -> Result<(u32, u32), ApiError> {
        let bad = |why: String| ApiError::new(StatusCode::BAD_REQUEST, format!("undecodable image: {why}"));
        let format = image::guess_format(bytes).map_err(|_| bad("not a PNG or JPEG image".into()))?;
        if !matches!(format, ImageFormat::Png | ImageFormat::Jpeg) {
            return Err(bad(format!("a {format:?} image; expected PNG or JPEG")));
        }
        let (w, h) = ImageReader::with_format(Cursor::new(bytes), format)
            .into_dimensions()
            .map_err(|e| bad(format!("cannot read the image header: {e}")))?;
        let pixels = u64::from(w) * u64::from(h);
        if pixels > self.max_pixels {
            return Err(ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!(
                    "the image is {w}x{h} = {pixels} pixels, over the limit of {} (--max-pixels)",
                    self.max_pixels
                ),
            ));
        }
        let (mw, mh) = self.min_size;
        if w < mw || h < mh {
            return Err(ApiError::new(
                StatusCode::UNPROCESSABLE_ENTITY,
                format!("the image is {w}x{h}, smaller than the model input {mw}x{mh}"),
            ));
        }
        Ok((w, h))
    }

    /// Checks, reserves and decodes one frame on the pool; `bytes` (and the caller's reservation
    /// for them) can go as soon as this returns.
    pub(crate) async fn decode(&self, bytes: Bytes, budget: &MemoryBudget) -> Result<Decoded, ApiError> {
        let (w, h) = self.dimensions(&bytes)?;
        // The RGB frame, and as much again for the decoder's own buffers and the undistorted copy.
        let reservation = budget.reserve(2 * 3 * w as usize * h as usize, "the decoded frame")?;
        let _slot = self
            .permits
            .acquire()
            .await
            .map_err(|_| ApiError::busy("shutting down"))?;
        let (lens, max_pixels) = (self.lens, self.max_pixels);
        let rgb = tokio::task::spawn_blocking(move || {
            let rgb = decode_rgb(&bytes, max_pixels)?;
            // Frames of the training data's camera are undistorted as its frames were.
            Ok::<_, DecodeError>(match lens {
                Some(lens) => lens.undistort_rgb_if_fits(rgb),
                None => rgb,
            })
        })
        .await
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("decoding failed: {e}")))?
        .map_err(|why| ApiError::new(StatusCode::BAD_REQUEST, format!("undecodable image: {why}")))?;
        Ok(Decoded {
            rgb,
            _reservation: reservation,
        })
    }
}
