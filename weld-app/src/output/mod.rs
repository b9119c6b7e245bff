//! Output writers shared by the commands: VTK XML files for ParaView and
//! atomic file writing (nothing half-written on disk).

pub mod charts;
pub mod cross_section;
pub mod vtk;

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes a file atomically: the content goes to `PATH.tmp` in the same folder,
/// which is renamed over `path` only after everything was written and flushed.
///
/// ```
/// let dir = std::env::temp_dir().join("keyhole-doc-atomic");
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = dir.join("a.txt");
/// weld_app::output::write_atomic(&p, |w| w.write_all(b"hello")).unwrap();
/// assert_eq!(std::fs::read_to_string(&p).unwrap(), "hello");
/// ```
pub fn write_atomic(path: &Path, body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut tmp: PathBuf = path.to_path_buf();
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    tmp.set_file_name(format!(".{name}.tmp"));
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        body(&mut w)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
