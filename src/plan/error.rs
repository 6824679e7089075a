//! What can go wrong in pipov's own passes, as the planners read their outputs.

/// What can go wrong in pipov's own passes (the extents pass, the reference frame, the probes,
/// `auto`'s estimate), with its own output, before POV-Ray's failures (those are
/// [`RenderError::Frame`]).
#[derive(Debug, thiserror::Error)]
pub enum PassError {
    #[error("cannot write a pass: {0}")]
    Write(std::io::Error),
    /// A pass's attempt directory does not hold its one image (the message names it).
    #[error("{0}")]
    Output(String),
    /// A pass's image cannot be decoded, or two of them do not match.
    #[error(transparent)]
    Image(#[from] crate::image::ImageError),
    #[error("no reference frame")]
    NoReference,
    #[error("a bright probe window is missing")]
    NoBrightWindow,
    #[error("a dynamic object is unbounded in frames {frames}")]
    Unbounded { frames: String },
    /// The extents pass's debug stream does not parse (the message says where).
    #[error("{0}")]
    Extents(String),
    #[error("the extents pass printed nothing for frame {0}")]
    NoExtents(i64),
}
