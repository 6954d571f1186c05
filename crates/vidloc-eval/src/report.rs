//! A Markdown report assembled section by section (`vidloc demo` and `vidloc eval` write
//! `report.md` with it), figures linked by paths relative to the report.

use std::path::Path;

use crate::EvalError;
use crate::atomic::write_string_atomic;

/// A Markdown document under construction.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    text: String,
}

impl Report {
    /// A report with a title.
    pub fn new(title: &str) -> Report {
        Report {
            text: format!("# {title}\n\n"),
        }
    }

    /// A `##` section heading.
    pub fn heading(&mut self, title: &str) -> &mut Report {
        self.text += &format!("## {title}\n\n");
        self
    }

    /// A paragraph (or any pre-formatted Markdown block, e.g. a table).
    pub fn paragraph(&mut self, text: &str) -> &mut Report {
        self.text += text.trim_end();
        self.text += "\n\n";
        self
    }

    /// A bullet list.
    pub fn bullets<S: AsRef<str>>(&mut self, items: &[S]) -> &mut Report {
        for i in items {
            self.text += &format!("- {}\n", i.as_ref());
        }
        self.text += "\n";
        self
    }

    /// An image with a caption, `path` relative to the report's directory.
    pub fn image(&mut self, path: &Path, caption: &str) -> &mut Report {
        let p = path.to_string_lossy().replace('\\', "/");
        self.text += &format!("![{caption}]({p})\n\n*{caption}*\n\n");
        self
    }

    /// The Markdown so far.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Write the report atomically.
    pub fn write(&self, path: &Path) -> Result<(), EvalError> {
        write_string_atomic(path, &self.text)
    }
}
