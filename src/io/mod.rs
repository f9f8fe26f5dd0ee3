//! temp
#![allow(missing_docs)]
use std::path::Path;
pub struct MapLoadOptions {
    pub unknown_is_free: bool,
}
pub fn load_map(_p: &Path, _o: &MapLoadOptions) -> crate::Result<crate::grid::Grid> {
    Err(crate::Error::bad_input("x"))
}
