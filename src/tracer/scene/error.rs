//! Why a scene could not be loaded.

use crate::error::ParamError;

/// Why a scene could not be loaded: one line naming the file or field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError(pub String);

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SceneError {}

impl From<ParamError> for SceneError {
    fn from(e: ParamError) -> Self {
        SceneError(e.to_string())
    }
}
