//! What POV-Ray's options can get wrong, with the file and line or the switch it is about.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum OptionsError {
    #[error("cannot read ini file {path}: {source}")]
    ReadIni {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("ini file {path} has no section [{section}]")]
    MissingSection { path: PathBuf, section: String },
    #[error("bad value for {option}: {value:?} ({why})")]
    BadValue {
        option: String,
        value: String,
        why: String,
    },
    #[error("no input file: give a .pov or .ini file, or Input_File_Name")]
    NoInput,
    #[error("{option} is not supported by pipov: {why}")]
    Refused { option: String, why: String },
}
