//! The command line (in progress).

pub fn main_with_args(_args: Vec<std::ffi::OsString>) -> i32 {
    0
}
