//! Command-line values that replace a scene's own, and their range checks.

use crate::error::{Error, Result};
use fuji_kernel::motion::Stages;

/// Command-line values that replace the scene's own.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--width`.
    pub width: Option<u32>,
    /// `--height`.
    pub height: Option<u32>,
    /// `--spp`.
    pub spp: Option<u32>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--grid-density`.
    pub grid_density: Option<f32>,
    /// `--motion-stages`.
    pub motion_stages: Option<Stages>,
}

pub(super) fn check_override(flag: &'static str, v: Option<u32>, max: u32) -> Result<()> {
    match v {
        Some(v) if v == 0 || v > max => Err(Error::Argument {
            flag,
            message: format!("expected an integer from 1 to {max}, found {v}"),
        }),
        _ => Ok(()),
    }
}
