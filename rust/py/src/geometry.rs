//! Bindings of the face-gear surface (shaper or grinding route, fillet) and
//! of the face-width limits. The Python layer (facegear_rs.geometry) wraps
//! the columns in a polars DataFrame and maps the code columns to names.

use facegear_core::geometry::face_gear::{face_gear_grid, FaceGearGrid, GridColumns, GridOptions, NodeStatus};
use facegear_core::geometry::fillet::fillet_grid;
use facegear_core::geometry::grinding::{default_wheel_radius, grinding_grid};
use facegear_core::geometry::limits::face_width_limits as core_limits;
use facegear_core::geometry::Flank;
use facegear_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{drive_from_py, Columns};
use crate::CoreResult;

fn flank_from(name: &str) -> CoreResult<Flank> {
    match name {
        "plus" => Ok(Flank::Plus),
        "minus" => Ok(Flank::Minus),
        other => Err(Error::invalid("flanks", other, "'plus' and/or 'minus'").into()),
    }
}

/// The face-gear surface as columns (see facegear_rs.geometry.face_gear_surface).
/// Codes: flank 0 = plus, 1 = minus; status as NodeStatus (0 ok, 1
/// no_convergence, 2 undercut, 3 pointed, 4 outside_tooth); surface 0 =
/// working, 1 = fillet.
#[pyfunction]
#[pyo3(signature = (drive, n_radial, n_height, flanks, generation, include_fillet, threads=None, wheel_radius_mm=None))]
#[allow(clippy::too_many_arguments)]
fn face_gear_surface_columns<'py>(
    py: Python<'py>,
    drive: &Bound<'py, PyAny>,
    n_radial: usize,
    n_height: usize,
    flanks: Vec<String>,
    generation: &str,
    include_fillet: bool,
    threads: Option<usize>,
    wheel_radius_mm: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = drive_from_py(drive)?;
    let fl: Vec<Flank> = flanks.iter().map(|s| flank_from(s)).collect::<CoreResult<_>>()?;
    if generation != "shaper" && generation != "grinding" {
        return Err(crate::PyCoreError(Error::invalid("generation", generation, "'shaper' or 'grinding'")).into());
    }
    let grinding = generation == "grinding";
    let opts = GridOptions { n_radial, n_height, flanks: fl, threads };
    let result = py.detach(|| -> facegear_core::Result<(FaceGearGrid, Option<FaceGearGrid>)> {
        let main = if grinding { grinding_grid(&d, &opts, wheel_radius_mm)? } else { face_gear_grid(&d, &opts)? };
        let fil = if include_fillet { Some(fillet_grid(&d, &opts)?) } else { None };
        Ok((main, fil))
    });
    let (main, fil) = result.map_err(crate::PyCoreError)?;
    let mut cols = vec![(main.columns, 0u8)];
    if let Some(f) = fil {
        cols.push((f.columns, 1u8));
    }
    // Working surface and fillet, one after the other (columns moved when
    // there is only one part).
    fn cat<T: Copy>(parts: &mut [(GridColumns, u8)], get: impl Fn(&mut GridColumns) -> &mut Vec<T>) -> Vec<T> {
        if parts.len() == 1 {
            return std::mem::take(get(&mut parts[0].0));
        }
        let mut v = Vec::new();
        for p in parts.iter_mut() {
            v.extend_from_slice(get(&mut p.0));
        }
        v
    }
    let surface: Vec<u8> = cols.iter().flat_map(|c| std::iter::repeat(c.1).take(c.0.status.len())).collect();
    let out = Columns::new(py);
    out.u8("flank_code", cat(&mut cols, |c| &mut c.flank))?;
    out.i64("i_radial", cat(&mut cols, |c| &mut c.i_radial))?;
    out.i64("j_height", cat(&mut cols, |c| &mut c.j_height))?;
    for (k, name) in GridColumns::F64_NAMES.iter().enumerate() {
        out.f64(name, cat(&mut cols, |c| &mut c.f64s[k]))?;
    }
    out.u8("status_code", cat(&mut cols, |c| &mut c.status))?;
    out.u8("surface_code", surface)?;
    Ok(out.finish())
}

/// Status names in code order.
#[pyfunction]
fn face_gear_status_names() -> Vec<&'static str> {
    NodeStatus::ALL.iter().map(|s| s.name()).collect()
}

/// Default dish-wheel pitch radius r_pg of the grinding route, mm.
#[pyfunction]
fn grinding_wheel_radius_mm(drive: &Bound<'_, PyAny>) -> PyResult<f64> {
    Ok(default_wheel_radius(&drive_from_py(drive)?))
}

/// Exact face-width limits and rack approximations, mm (None: not found;
/// `notes` says why).
#[pyfunction]
fn face_width_limits_mm<'py>(py: Python<'py>, drive: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let d = drive_from_py(drive)?;
    let l = py.detach(|| core_limits(&d)).map_err(crate::PyCoreError)?;
    let out = PyDict::new(py);
    out.set_item("inner_limit_mm", l.inner_limit_mm)?;
    out.set_item("inner_limit_plus_mm", l.inner_limit_plus_mm)?;
    out.set_item("inner_limit_minus_mm", l.inner_limit_minus_mm)?;
    out.set_item("outer_limit_mm", l.outer_limit_mm)?;
    out.set_item("inner_limit_rack_mm", l.inner_limit_rack_mm)?;
    out.set_item("outer_limit_rack_mm", l.outer_limit_rack_mm)?;
    out.set_item("notes", l.notes)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(face_gear_surface_columns, m)?)?;
    m.add_function(wrap_pyfunction!(face_gear_status_names, m)?)?;
    m.add_function(wrap_pyfunction!(grinding_wheel_radius_mm, m)?)?;
    m.add_function(wrap_pyfunction!(face_width_limits_mm, m)?)?;
    Ok(())
}
