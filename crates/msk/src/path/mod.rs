//! Geometry paths: length, speed, moment arms and force transmission with wrapping
//! (OpenSim GeometryPath; SIMM/OpenSim wrapping after Delp et al. 2007, IEEE TBME 54:1940,
//! doi:10.1109/TBME.2007.901024; obstacle sets after Garner & Pandy 2000, Comput Methods Biomech
//! Biomed Engin 3:1, doi:10.1080/10255840008915251).

mod geometry_path;
pub mod wrap;

pub use geometry_path::{
    PathEntry, PathEntrySource, PathWorkspace, WrapCache, apply_path_tension, update_path_geometry, update_path_speed,
};
