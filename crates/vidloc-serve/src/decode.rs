//! Image decoding off the inference worker. Decoding ran on the worker thread, so a 20000×20000
//! PNG (389 KB on the wire, 1.2 GB decoded) held it for seconds and stalled every session. Now a
//! frame is checked from its header first — format, media type, pixel count against
//! [`crate::Limits::max_pixels`], size against the model input — its decoded bytes are reserved
//! from the memory budget, and it is decoded on a blocking thread of a pool bounded by
//! [`crate::Limits::decode_threads`], while the worker keeps running other sessions' frames.
//!
//! [`decode_rgb`] and [`decode_depth`] are the one place the bytes become pixels, through
//! vidloc-data's pixel-limited decoders with the service's limit.
//!
//! A frame is one image as the body (colour), or, for models that read depth (RGB-D runs, the
//! SCoRe Forest), a `multipart/form-data` body with the parts `color` (PNG or JPEG; `rgb` is
//! accepted too) and `depth` (a 16-bit single-channel PNG, `depth_scale` units per metre).

use std::io::Cursor;
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::extract::{FromRequest, Multipart, Request};
use axum::http::request::Parts;
use axum::http::{HeaderMap, StatusCode, header};
use image::{ImageFormat, ImageReader};
use tokio::sync::Semaphore;
use vidloc_data::image::{
    DecodeError, DecodeLimits, DepthImage, RgbImage, depth_from_bytes_limited, rgb_from_bytes_limited,
};
use vidloc_data::lens::CameraLens;

use crate::errors::ApiError;
use crate::limits::{MemoryBudget, Reservation};
use crate::model::ModelInfo;

/// Media types a frame may be sent as (a missing `Content-Type` is accepted too).
const MEDIA_TYPES: [&str; 4] = ["image/png", "image/jpeg", "application/octet-stream", MULTIPART];

/// The media type of a frame with colour and depth parts.
const MULTIPART: &str = "multipart/form-data";

/// The encoded images of one frame request.
#[derive(Debug, Default)]
pub(crate) struct FrameParts {
    pub(crate) color: Option<Bytes>,
    pub(crate) depth: Option<Bytes>,
}

fn bad_request(why: String) -> ApiError {
    ApiError::new(StatusCode::BAD_REQUEST, why)
}

/// The images of a frame body already read (within the limits): the body itself as the
/// colour image, or a multipart body's `color` and `depth` parts (`parts`: the request's head,
/// whose extensions say the body limit was applied already).
pub(crate) async fn frame_parts(parts: Parts, bytes: Bytes) -> Result<FrameParts, ApiError> {
    if media_type(&parts.headers).as_deref() != Some(MULTIPART) {
        return Ok(FrameParts {
            color: Some(bytes),
            depth: None,
        });
    }
    let request = Request::from_parts(parts, Body::from(bytes));
    let mut multipart = Multipart::from_request(request, &())
        .await
        .map_err(|e| bad_request(format!("bad multipart body: {}", e.body_text())))?;
    let mut found = FrameParts::default();
    while let Some(field) = multipart
        .next_field()
        .await
        .map_err(|e| bad_request(format!("bad multipart body: {e}")))?
    {
        let name = field.name().unwrap_or("").to_string();
        let slot = match name.as_str() {
            "color" | "rgb" => &mut found.color,
            "depth" => &mut found.depth,
            other => {
                return Err(bad_request(format!(
                    "unknown part {:?}: a frame has the parts color and depth",
                    crate::errors::echo(other)
                )));
            }
        };
        if slot.is_some() {
            return Err(bad_request(format!("the part {name} is given twice")));
        }
        let data = field
            .bytes()
            .await
            .map_err(|e| bad_request(format!("bad multipart body: {e}")))?;
        *slot = Some(data);
    }
    Ok(found)
}

/// The essence of `Content-Type`, lower case (parameters dropped), if there is one.
fn media_type(headers: &HeaderMap) -> Option<String> {
    let value = headers.get(header::CONTENT_TYPE)?;
    let given = value.to_str().unwrap_or("");
    Some(given.split(';').next().unwrap_or("").trim().to_ascii_lowercase())
}

/// The bounded decoding pool and what a frame must satisfy.
#[derive(Debug, Clone)]
pub(crate) struct Decoder {
    permits: Arc<Semaphore>,
    max_pixels: u64,
    /// The model input, width × height: smaller frames are refused (422).
    min_size: (u32, u32),
    /// The training camera's lens: frames are undistorted here too, off the worker.
    lens: Option<CameraLens>,
    needs_color: bool,
    needs_depth: bool,
}

/// A decoded frame and the budget its pixels hold.
pub(crate) struct Decoded {
    pub(crate) rgb: Option<RgbImage>,
    /// Depth in metres.
    pub(crate) depth: Option<DepthImage>,
    pub(crate) _reservation: Reservation,
}

/// 415 unless `Content-Type` is missing or one of [`MEDIA_TYPES`] (parameters ignored).
pub(crate) fn check_media_type(headers: &HeaderMap) -> Result<(), ApiError> {
    let Some(essence) = media_type(headers) else {
        return Ok(());
    };
    let given = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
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

/// The metres of an encoded 16-bit depth PNG of `units_per_metre`, under the pixel limit.
fn decode_depth(bytes: &[u8], units_per_metre: f64, max_pixels: u64) -> Result<DepthImage, DecodeError> {
    depth_from_bytes_limited(bytes, units_per_metre, DecodeLimits { max_pixels })
}

impl Decoder {
    pub(crate) fn new(threads: usize, max_pixels: u64, model: &ModelInfo) -> Decoder {
        Decoder {
            permits: Arc::new(Semaphore::new(threads.max(1))),
            max_pixels,
            min_size: model.input_size,
            lens: model.lens,
            needs_color: model.needs_color,
            needs_depth: model.needs_depth,
        }
    }

    /// Width and height from the image header, with the checks that need nothing else.
    fn dimensions(&self, bytes: &[u8]) -> Result<(u32, u32), ApiError> {
        let bad = |why: String| ApiError::new(StatusCode::BAD_REQUEST, format!("undecodable image: {why}"));
        if bytes.is_empty() {
            return Err(bad("empty image: expected a PNG or JPEG image".into()));
        }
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

    /// Checks, reserves and decodes one frame on the pool (depth of `units_per_metre` per
    /// metre); `parts` (and the caller's reservation for them) can go as soon as this returns.
    /// A part the model does not read is not decoded.
    pub(crate) async fn decode(
        &self,
        parts: FrameParts,
        units_per_metre: f64,
        budget: &MemoryBudget,
    ) -> Result<Decoded, ApiError> {
        let unusable = |why: String| ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, why);
        let color = if self.needs_color { parts.color } else { None };
        let depth = if self.needs_depth { parts.depth } else { None };
        if self.needs_color && color.is_none() {
            return Err(unusable(
                "no colour image: send it as the body, or as the part color of a multipart/form-data body"
                    .into(),
            ));
        }
        if self.needs_depth && depth.is_none() {
            return Err(unusable(
                "no depth image, which the model needs: send a multipart/form-data body with the parts \
                 color and depth (a 16-bit PNG, depth_scale units per metre)"
                    .into(),
            ));
        }
        let mut bytes = 0;
        if let Some(c) = &color {
            let (w, h) = self.dimensions(c)?;
            // The RGB frame, and as much again for the decoder's buffers and the undistorted copy.
            bytes += 2 * 3 * w as usize * h as usize;
        }
        if let Some(d) = &depth {
            let (w, h) = self.dimensions(d)?;
            // 16-bit samples decoded, then metres as f32, and an undistorted copy.
            bytes += (2 + 4 + 4) * w as usize * h as usize;
        }
        let reservation = budget.reserve(bytes, "the decoded frame")?;
        let _slot = self
            .permits
            .acquire()
            .await
            .map_err(|_| ApiError::busy("shutting down"))?;
        let (lens, max_pixels) = (self.lens, self.max_pixels);
        let (rgb, depth) = tokio::task::spawn_blocking(move || {
            // Frames of the training data's camera are undistorted as its frames were.
            let rgb = color
                .map(|c| decode_rgb(&c, max_pixels))
                .transpose()
                .map_err(|why| format!("undecodable image: {why}"))?
                .map(|rgb| match lens {
                    Some(lens) => lens.undistort_rgb_if_fits(rgb),
                    None => rgb,
                });
            let depth = depth
                .map(|d| decode_depth(&d, units_per_metre, max_pixels))
                .transpose()
                .map_err(|why| format!("undecodable depth image: {why}"))?
                .map(|depth| match lens {
                    Some(lens) => lens.undistort_depth_if_fits(depth),
                    None => depth,
                });
            Ok::<_, String>((rgb, depth))
        })
        .await
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("decoding failed: {e}")))?
        .map_err(|why| ApiError::new(StatusCode::BAD_REQUEST, why))?;
        Ok(Decoded {
            rgb,
            depth,
            _reservation: reservation,
        })
    }
}
