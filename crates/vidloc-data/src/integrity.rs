//! Content checksums for every artefact vidloc writes and loads again later (checkpoints, the
//! run's configuration, forest models, frame and feature caches), so that a damaged file — a
//! flipped byte, a truncation, bytes appended — is an error naming the file, never a model that
//! loads and silently answers wrong. (Measured before: 12 of 12 single-byte flips in a
//! checkpoint's tensor data loaded with exit 0; one turned a rotation median of 11.8° into
//! 119.5°.)
//!
//! The checksum is XXH3-128 of the file's bytes: a corruption check, not a defence against
//! someone who can also rewrite the checksum. Two forms:
//!
//! * a **sealed** single file ([`seal`] / [`unseal`]): the 16-byte digest of everything before
//!   it is appended to the file itself (the forest model), so the file stays self-contained;
//! * a **manifest** ([`Manifest`], `checksums.json`) beside the files of a directory (a
//!   checkpoint, a run directory) listing each file's size and digest. The manifest checks
//!   itself: its bytes must be exactly what [`Manifest::write`] writes, and it carries the digest
//!   of its own entries, so a flipped byte in it is caught too.
//!
//! Caches keep their digest in their JSON header ([`Digest`] serialises as 32 hex digits).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use xxhash_rust::xxh3::Xxh3;

use crate::DataError;
use crate::atomic::{Commit, write_committed};

/// The checksum algorithm, as named in manifests and errors.
pub const ALGORITHM: &str = "xxh3-128";
/// File name of a directory's manifest.
pub const MANIFEST_FILE: &str = "checksums.json";
/// Bytes [`seal`] appends.
pub const SEAL_BYTES: usize = 16;

/// An XXH3-128 digest; written as 32 lowercase hex digits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Digest(pub u128);

impl Digest {
    /// The digest of `bytes`.
    pub fn of(bytes: &[u8]) -> Digest {
        Digest(xxhash_rust::xxh3::xxh3_128(bytes))
    }

    /// The digest and length of the file at `path`, read in blocks.
    pub fn of_file(path: &Path) -> Result<(Digest, u64), DataError> {
        let mut file = std::fs::File::open(path).map_err(|e| DataError::io(path, e))?;
        let mut hasher = Xxh3::new();
        let mut buf = vec![0u8; 1 << 20];
        let mut len = 0u64;
        loop {
            let n = file.read(&mut buf).map_err(|e| DataError::io(path, e))?;
            if n == 0 {
                break;
            }
            hasher.update(&buf[..n]);
            len += n as u64;
        }
        Ok((Digest(hasher.digest128()), len))
    }

    /// A digest computed from the pieces of a content, in order ([`DigestBuilder::update`]).
    pub fn builder() -> DigestBuilder {
        DigestBuilder(Box::new(Xxh3::new()))
    }

    /// Parses 32 lowercase hex digits (the only form written).
    pub fn parse(text: &str) -> Option<Digest> {
        let canonical = text.len() == 32 && text.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
        canonical
            .then(|| u128::from_str_radix(text, 16).ok())
            .flatten()
            .map(Digest)
    }
}

/// The digest of a content written piece by piece: the same as [`Digest::of`] of the pieces
/// joined.
pub struct DigestBuilder(Box<Xxh3>);

impl DigestBuilder {
    /// Adds the next piece.
    pub fn update(&mut self, bytes: &[u8]) {
        self.0.update(bytes);
    }

    /// The digest of everything added.
    pub fn finish(&self) -> Digest {
        Digest(self.0.digest128())
    }
}

impl std::fmt::Display for Digest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:032x}", self.0)
    }
}

impl serde::Serialize for Digest {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> serde::Deserialize<'de> for Digest {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Digest, D::Error> {
        let text = String::deserialize(d)?;
        Digest::parse(&text)
            .ok_or_else(|| serde::de::Error::custom(format!("not an {ALGORITHM} digest: {text:?}")))
    }
}

/// The error for a file whose content is not what its checksum says.
pub fn mismatch(path: &Path, detail: impl std::fmt::Display) -> DataError {
    DataError::file(path, format!("checksum mismatch ({detail}): the file is damaged"))
}

/// The error for a file read back as `read` bytes that are not the `written` bytes whose digest
/// was `expected` (a cache's data file against its header), naming `path`.
pub fn content_mismatch(path: &Path, read: u64, written: u64, expected: Digest) -> DataError {
    mismatch(
        path,
        format!("{read} bytes read, {written} written with {ALGORITHM} {expected}"),
    )
}

/// Appends the digest of `bytes` to them (see the module docs).
pub fn seal(bytes: &mut Vec<u8>) {
    let digest = Digest::of(bytes);
    bytes.extend_from_slice(&digest.0.to_le_bytes());
}

/// The content of a [`seal`]ed file: its bytes without the digest, if the digest matches;
/// `path` only names the file in the error.
pub fn unseal<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a [u8], DataError> {
    if bytes.len() < SEAL_BYTES {
        return Err(mismatch(
            path,
            format!("{} bytes, shorter than its {ALGORITHM} checksum", bytes.len()),
        ));
    }
    let (content, tail) = bytes.split_at(bytes.len() - SEAL_BYTES);
    let stored = Digest(u128::from_le_bytes(tail.try_into().expect("16 bytes")));
    let found = Digest::of(content);
    if stored != found {
        return Err(mismatch(
            path,
            format!("{ALGORITHM} stored {stored}, content {found}"),
        ));
    }
    Ok(content)
}

/// One file of a [`Manifest`].
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Entry {
    pub bytes: u64,
    pub digest: Digest,
}

/// The sizes and digests of some files of one directory (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    pub algorithm: String,
    /// File name (relative to the directory) → size and digest.
    pub files: BTreeMap<String, Entry>,
    /// Digest of `files` as serialised compactly: the manifest's own check.
    pub manifest: Digest,
}

/// Whether a file was checked against a manifest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verified {
    /// Its size and digest match the manifest.
    Checked,
    /// The directory has no manifest (written before checksums existed): loaded unchecked.
    NoManifest,
}

fn files_digest(files: &BTreeMap<String, Entry>) -> Digest {
    Digest::of(
        serde_json::to_string(files)
            .expect("manifest entries serialise")
            .as_bytes(),
    )
}

impl Manifest {
    /// The manifest of the files `names` in `dir`, from their content now.
    pub fn of(dir: &Path, names: &[&str]) -> Result<Manifest, DataError> {
        let mut files = BTreeMap::new();
        for name in names {
            let (digest, bytes) = Digest::of_file(&dir.join(name))?;
            files.insert(name.to_string(), Entry { bytes, digest });
        }
        let manifest = files_digest(&files);
        Ok(Manifest {
            algorithm: ALGORITHM.into(),
            files,
            manifest,
        })
    }

    fn text(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serialises");
        text.push('\n');
        text
    }

    /// Writes `dir/checksums.json`, committed as `commit` says ([`crate::atomic`]).
    pub fn write(&self, dir: &Path, commit: Commit) -> Result<(), DataError> {
        let path = dir.join(MANIFEST_FILE);
        let text = self.text();
        write_committed(&path, commit, |w| w.write_all(text.as_bytes())).map_err(|e| DataError::io(&path, e))
    }

    /// Reads and checks `dir/checksums.json`; `None` if there is none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, DataError> {
        let path = dir.join(MANIFEST_FILE);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(DataError::io(&path, e)),
        };
        let parsed: Manifest = std::str::from_utf8(&bytes)
            .ok()
            .and_then(|t| serde_json::from_str(t).ok())
            .ok_or_else(|| mismatch(&path, "the manifest does not parse"))?;
        if parsed.algorithm != ALGORITHM
            || parsed.manifest != files_digest(&parsed.files)
            || parsed.text().as_bytes() != bytes.as_slice()
        {
            return Err(mismatch(&path, "the manifest does not match its own checksum"));
        }
        Ok(Some(parsed))
    }

    /// Checks `dir/name` against the manifest of `dir`: an error naming the file if the manifest
    /// is damaged, does not list the file, or the file's size or digest differ.
    pub fn verify_file(dir: &Path, name: &str) -> Result<Verified, DataError> {
        match Manifest::read(dir)? {
            Some(manifest) => manifest.check(dir, name).map(|()| Verified::Checked),
            None => Ok(Verified::NoManifest),
        }
    }

    /// Checks every file this manifest (read from `dir`) lists.
    pub fn check_all(&self, dir: &Path) -> Result<(), DataError> {
        self.files.keys().try_for_each(|name| self.check(dir, name))
    }

    /// Checks `dir/name` against this manifest's entry for it.
    fn check(&self, dir: &Path, name: &str) -> Result<(), DataError> {
        let path = dir.join(name);
        let entry = self.files.get(name).ok_or_else(|| {
            mismatch(
                &path,
                format!("not listed in {}", dir.join(MANIFEST_FILE).display()),
            )
        })?;
        if !path.exists() {
            return Err(mismatch(
                &path,
                format!("missing, though {MANIFEST_FILE} lists it"),
            ));
        }
        let (digest, bytes) = Digest::of_file(&path)?;
        if bytes != entry.bytes {
            return Err(mismatch(
                &path,
                format!("{bytes} bytes, {} when written", entry.bytes),
            ));
        }
        if digest != entry.digest {
            return Err(mismatch(
                &path,
                format!("{ALGORITHM} {digest}, {} when written", entry.digest),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flip_each(bytes: &[u8], every: usize) -> impl Iterator<Item = Vec<u8>> + '_ {
        (0..bytes.len()).step_by(every).map(move |i| {
            let mut b = bytes.to_vec();
            b[i] ^= 0x01;
            b
        })
    }

    #[test]
    fn a_sealed_buffer_unseals_and_every_flip_or_extension_is_caught() {
        let mut bytes: Vec<u8> = (0..5000u32).map(|i| (i * 7 % 251) as u8).collect();
        let content = bytes.clone();
        seal(&mut bytes);
        assert_eq!(unseal(&bytes, Path::new("m")).unwrap(), content.as_slice());
        for damaged in flip_each(&bytes, 97) {
            let msg = unseal(&damaged, Path::new("m")).unwrap_err().to_string();
            assert!(msg.contains("checksum mismatch"), "{msg}");
        }
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0; 100]);
        assert!(unseal(&longer, Path::new("m")).is_err());
        assert!(unseal(&bytes[..bytes.len() - 1], Path::new("m")).is_err());
        assert!(unseal(&[1, 2, 3], Path::new("m")).is_err());
    }

    #[test]
    fn a_manifest_verifies_its_files_and_catches_damage_in_them_and_in_itself() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.bin"), vec![7u8; 3000]).unwrap();
        std::fs::write(dir.path().join("b.json"), b"{\"x\": 1}").unwrap();
        assert_eq!(
            Manifest::verify_file(dir.path(), "a.bin").unwrap(),
            Verified::NoManifest
        );
        Manifest::of(dir.path(), &["a.bin", "b.json"])
            .unwrap()
            .write(dir.path(), Commit::Atomic)
            .unwrap();
        assert_eq!(
            Manifest::verify_file(dir.path(), "a.bin").unwrap(),
            Verified::Checked
        );
        assert_eq!(
            Manifest::verify_file(dir.path(), "b.json").unwrap(),
            Verified::Checked
        );
        let err = Manifest::verify_file(dir.path(), "c.bin")
            .unwrap_err()
            .to_string();
        assert!(err.contains("not listed"), "{err}");

        // Damage in a listed file: a flip, bytes appended.
        let a = dir.path().join("a.bin");
        let original = std::fs::read(&a).unwrap();
        for damaged in flip_each(&original, 211) {
            std::fs::write(&a, &damaged).unwrap();
            let err = Manifest::verify_file(dir.path(), "a.bin")
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("checksum mismatch") && err.contains("a.bin"),
                "{err}"
            );
        }
        let mut longer = original.clone();
        longer.push(0);
        std::fs::write(&a, &longer).unwrap();
        assert!(Manifest::verify_file(dir.path(), "a.bin").is_err());
        std::fs::write(&a, &original).unwrap();

        // Damage anywhere in the manifest itself.
        let m = dir.path().join(MANIFEST_FILE);
        let text = std::fs::read(&m).unwrap();
        for damaged in flip_each(&text, 1) {
            std::fs::write(&m, &damaged).unwrap();
            let err = Manifest::verify_file(dir.path(), "a.bin")
                .unwrap_err()
                .to_string();
            assert!(err.contains("checksum mismatch"), "{err}");
        }
        std::fs::write(&m, &text).unwrap();
        assert_eq!(
            Manifest::verify_file(dir.path(), "a.bin").unwrap(),
            Verified::Checked
        );
    }

    #[test]
    fn digests_print_and_parse_as_32_lowercase_hex_digits_only() {
        let d = Digest::of(b"vidloc");
        assert_eq!(Digest::parse(&d.to_string()), Some(d));
        assert_eq!(Digest::parse(&d.to_string().to_uppercase()), None);
        assert_eq!(Digest::parse("12"), None);
        // XXH3-128 of the empty input (the reference value of the xxHash project).
        assert_eq!(Digest::of(b"").to_string(), "99aa06d3014798d86001c324468d497f");
    }
}
