//! Bindings of the method-of-characteristics stress solver (`sfr_core::stress::characteristics`).
//! Angles in degrees, lengths in d, stresses in units of `f_g d`. Meshes are returned
//! as [`MeshNodes`] of 1-D numpy arrays (`triangles` flat, 3 indices per triangle).

use crate::enums::{Base, Branch};
use crate::{arr2, to_py};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sfr_core::mesh::Grid;
use sfr_core::presets::stress_fields as presets;
use sfr_core::stress::characteristics::goursat::goursat;
use sfr_core::stress::characteristics::lattice::{End, March};
use sfr_core::stress::characteristics::{CharMesh, Moc, Node, MAX_NODES};
use sfr_core::stress::MohrCoulomb;

/// A characteristic mesh's node arrays: `x`, `y`, `p`, `psi`, the α and β line indices
/// `ia`, `ib`, the previous node on each line `prev_alpha`, `prev_beta` (-1: none), the
/// node `kind`, and `triangles` (flat, 3 node indices per triangle).
#[pyclass(frozen, module = "sfr._core")]
pub struct MeshNodes {
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
    #[pyo3(get)]
    p: Py<PyArray1<f64>>,
    #[pyo3(get)]
    psi: Py<PyArray1<f64>>,
    #[pyo3(get)]
    ia: Py<PyArray1<i64>>,
    #[pyo3(get)]
    ib: Py<PyArray1<i64>>,
    #[pyo3(get)]
    prev_alpha: Py<PyArray1<i64>>,
    #[pyo3(get)]
    prev_beta: Py<PyArray1<i64>>,
    #[pyo3(get)]
    kind: Py<PyArray1<i64>>,
    #[pyo3(get)]
    triangles: Py<PyArray1<i64>>,
}

fn mesh_nodes(py: Python<'_>, m: &CharMesh) -> MeshNodes {
    let f = |g: fn(&Node) -> f64| PyArray1::from_vec(py, m.nodes.iter().map(g).collect()).unbind();
    let i = |v: &[i64]| PyArray1::from_vec(py, v.to_vec()).unbind();
    MeshNodes {
        x: f(|n| n.x),
        y: f(|n| n.y),
        p: f(|n| n.p),
        psi: f(|n| n.psi),
        ia: i(&m.ia),
        ib: i(&m.ib),
        prev_alpha: i(&m.prev_alpha),
        prev_beta: i(&m.prev_beta),
        kind: PyArray1::from_vec(py, m.kind.iter().map(|k| *k as i64).collect()).unbind(),
        triangles: PyArray1::from_vec(py, m.triangles.iter().flat_map(|t| t.iter().map(|&v| v as i64)).collect())
            .unbind(),
    }
}

/// Half-space under a level or inclined free surface (Cauchy problem).
#[pyfunction]
#[pyo3(signature = (phi, slope=0.0, surcharge=0.0, branch=Branch::Active, length=10.0, n=40))]
pub fn moc_half_space<'py>(
    py: Python<'py>,
    phi: f64,
    slope: f64,
    surcharge: f64,
    branch: Branch,
    length: f64,
    n: usize,
) -> PyResult<MeshNodes> {
    let b = branch.core();
    let s = crate::run_interruptible(py, || presets::half_space(phi, slope, surcharge, b, length, n))?;
    Ok(mesh_nodes(py, &s.mesh))
}

/// Material behind a vertical wall of friction angle `phi_w` (mixed problem).
#[pyfunction]
#[pyo3(signature = (phi, phi_w=0.0, surcharge=1.0, branch=Branch::Active, length=10.0, n=40))]
pub fn moc_retaining_wall<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    surcharge: f64,
    branch: Branch,
    length: f64,
    n: usize,
) -> PyResult<MeshNodes> {
    let b = branch.core();
    let s = crate::run_interruptible(py, || presets::retaining_wall(phi, phi_w, surcharge, b, length, n))?;
    Ok(mesh_nodes(py, &s.mesh))
}

/// Finite-width silo with walls of friction angle `phi_w`.
#[pyfunction]
#[pyo3(signature = (phi, phi_w, width, height, surcharge=0.0, n=40, branch=Branch::Active))]
#[allow(clippy::too_many_arguments)]
pub fn moc_silo<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    width: f64,
    height: f64,
    surcharge: f64,
    n: usize,
    branch: Branch,
) -> PyResult<MeshNodes> {
    let b = branch.core();
    let s = crate::run_interruptible(py, || presets::silo(phi, phi_w, width, height, surcharge, n, b))?;
    Ok(mesh_nodes(py, &s.mesh))
}

/// Wedge hopper (apex at the origin, walls at `theta_w` from the vertical).
#[pyfunction]
#[pyo3(signature = (phi, phi_w, theta_w, height, bottom, surcharge=0.0, n=40, branch=Branch::Active))]
#[allow(clippy::too_many_arguments)]
pub fn moc_hopper<'py>(
    py: Python<'py>,
    phi: f64,
    phi_w: f64,
    theta_w: f64,
    height: f64,
    bottom: f64,
    surcharge: f64,
    n: usize,
    branch: Branch,
) -> PyResult<MeshNodes> {
    let b = branch.core();
    let s = crate::run_interruptible(py, || presets::hopper(phi, phi_w, theta_w, height, bottom, surcharge, n, b))?;
    Ok(mesh_nodes(py, &s.mesh))
}

/// A strip footing at collapse: `qu` (mean base pressure), `fan_angle` (degrees), the
/// right-half `mesh`, the base pressure `base_sigma` at `base_x` (smooth base).
#[pyclass(frozen, module = "sfr._core")]
pub struct FootingSolution {
    #[pyo3(get)]
    qu: f64,
    #[pyo3(get)]
    fan_angle: f64,
    #[pyo3(get)]
    mesh: Py<MeshNodes>,
    #[pyo3(get)]
    base_x: Py<PyArray1<f64>>,
    #[pyo3(get)]
    base_sigma: Py<PyArray1<f64>>,
}

/// Strip footing (right half).
#[pyfunction]
#[pyo3(signature = (phi, half_width=1.0, surcharge=0.0, cohesion=0.0, gamma=1.0, base=Base::Smooth, n=80, fan_density=20.0))]
#[allow(clippy::too_many_arguments)]
pub fn moc_footing(
    py: Python<'_>,
    phi: f64,
    half_width: f64,
    surcharge: f64,
    cohesion: f64,
    gamma: f64,
    base: Base,
    n: usize,
    fan_density: f64,
) -> PyResult<FootingSolution> {
    let b = base.core();
    let r = py
        .detach(|| presets::footing(phi, half_width, surcharge, cohesion, gamma, b, n, fan_density))
        .map_err(to_py)?;
    Ok(FootingSolution {
        qu: r.qu,
        fan_angle: r.fan_angle.to_degrees(),
        mesh: Py::new(py, mesh_nodes(py, &r.solution.mesh))?,
        base_x: PyArray1::from_vec(py, r.base.iter().map(|b| b.0).collect()).unbind(),
        base_sigma: PyArray1::from_vec(py, r.base.iter().map(|b| b.1).collect()).unbind(),
    })
}

/// Linear interpolation of a mesh (node arrays and flat triangles) onto the cell
/// centres of the grid `(nx, ny, cell, x0, y0)`; returns `(p, psi, mask)` of shape
/// `(ny, nx)` (`mask` 1.0 where solved, else 0.0; `p = psi = 0` there).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn moc_to_grid<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    p: PyReadonlyArray1<'py, f64>,
    psi: PyReadonlyArray1<'py, f64>,
    triangles: PyReadonlyArray1<'py, i64>,
    grid: (usize, usize, f64, f64, f64),
) -> PyResult<(Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>, Bound<'py, numpy::PyArray2<f64>>)> {
    let (nx, ny, cell, x0, y0) = grid;
    let (x, y, p, psi, t) = (x.as_array(), y.as_array(), p.as_array(), psi.as_array(), triangles.as_array());
    let n = x.len();
    if y.len() != n || p.len() != n || psi.len() != n {
        return Err(PyValueError::new_err(format!(
            "x, y, p, psi must have the same length, got {}, {}, {}, {}",
            n,
            y.len(),
            p.len(),
            psi.len()
        )));
    }
    if t.len() % 3 != 0 {
        return Err(PyValueError::new_err(format!("triangles must hold 3 indices each, got {} values", t.len())));
    }
    let mut mesh = CharMesh::default();
    for k in 0..n {
        let nd = Node { x: x[k], y: y[k], p: p[k], psi: psi[k] };
        if !(nd.x.is_finite() && nd.y.is_finite() && nd.p.is_finite() && nd.psi.is_finite()) {
            return Err(PyValueError::new_err(format!("invalid node {k}: allowed finite x, y, p, psi")));
        }
        mesh.nodes.push(nd);
    }
    let tv: Vec<i64> = t.iter().copied().collect();
    for c in tv.chunks(3) {
        let mut tri = [0u32; 3];
        for (k, &v) in c.iter().enumerate() {
            if v < 0 || v as usize >= n {
                return Err(PyValueError::new_err(format!("invalid triangle index = {v}: allowed 0 <= index < {n}")));
            }
            tri[k] = v as u32;
        }
        mesh.triangles.push(tri);
    }
    let g = Grid::new(nx, ny, cell, x0, y0).map_err(to_py)?;
    let (field, mask) = crate::run_interruptible(py, || mesh.to_grid(&g))?;
    let m: Vec<f64> = mask.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
    Ok((arr2(py, ny, nx, field.p)?, arr2(py, ny, nx, field.psi)?, arr2(py, ny, nx, m)?))
}

fn nodes(
    name: &str,
    x: &PyReadonlyArray1<'_, f64>,
    y: &PyReadonlyArray1<'_, f64>,
    p: &PyReadonlyArray1<'_, f64>,
    psi: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<Node>> {
    let (x, y, p, psi) = (x.as_array(), y.as_array(), p.as_array(), psi.as_array());
    let n = x.len();
    if y.len() != n || p.len() != n || psi.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name}: x, y, p, psi must have the same length, got {}, {}, {}, {}",
            n,
            y.len(),
            p.len(),
            psi.len()
        )));
    }
    Ok((0..n).map(|k| Node { x: x[k], y: y[k], p: p[k], psi: psi[k] }).collect())
}

/// General Cauchy problem: data `(x, y, p, psi)` (psi in rad) on a non-characteristic
/// curve, open ends, material of friction `phi` (degrees) under the uniform body force
/// `body` (units of `f_g`). `inward` points from the curve into the material; the data
/// order is reversed automatically if needed.
#[pyfunction]
#[pyo3(signature = (x, y, p, psi, phi, inward=(0.0, -1.0), body=(0.0, -1.0)))]
#[allow(clippy::too_many_arguments)]
pub fn moc_cauchy<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    p: PyReadonlyArray1<'py, f64>,
    psi: PyReadonlyArray1<'py, f64>,
    phi: f64,
    inward: (f64, f64),
    body: (f64, f64),
) -> PyResult<MeshNodes> {
    let data = nodes("data", &x, &y, &p, &psi)?;
    let mat = MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    if !(inward.0.is_finite() && inward.1.is_finite()) || (inward.0 == 0.0 && inward.1 == 0.0) {
        return Err(PyValueError::new_err(format!("invalid inward = {inward:?}: allowed a finite non-zero vector")));
    }
    let moc = Moc::new(mat, body).map_err(to_py)?;
    let spec = March {
        data,
        inward,
        first: End::default(),
        last: End::default(),
        fan_density: 20.0,
        y_min: f64::NEG_INFINITY,
        max_nodes: MAX_NODES,
    };
    let mesh = crate::run_interruptible(py, || presets::march_either(&moc, &spec))?;
    Ok(mesh_nodes(py, &mesh))
}

/// The nodes of a line given as an `(n, 4)` array of `(x, y, p, psi)` rows.
fn line_nodes(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Node>> {
    let v = a.as_array();
    if v.ncols() != 4 {
        return Err(PyValueError::new_err(format!("{name} must have shape (n, 4), got {:?}", v.dim())));
    }
    Ok(v.rows().into_iter().map(|r| Node { x: r[0], y: r[1], p: r[2], psi: r[3] }).collect())
}

/// General Goursat problem: nodes `(x, y, p, psi)` (rows of `(n, 4)` arrays) along an α
/// line and a β line from a common first point (a β "line" with all nodes at the first
/// point is a centred fan).
#[pyfunction]
#[pyo3(signature = (alpha_line, beta_line, phi, body=(0.0, -1.0)))]
pub fn moc_goursat<'py>(
    py: Python<'py>,
    alpha_line: PyReadonlyArray2<'py, f64>,
    beta_line: PyReadonlyArray2<'py, f64>,
    phi: f64,
    body: (f64, f64),
) -> PyResult<MeshNodes> {
    let a = line_nodes("alpha_line", &alpha_line)?;
    let b = line_nodes("beta_line", &beta_line)?;
    let mat = MohrCoulomb::from_degrees(phi).map_err(to_py)?;
    let moc = Moc::new(mat, body).map_err(to_py)?;
    let mesh = crate::run_interruptible(py, || goursat(&moc, &a, &b))?;
    Ok(mesh_nodes(py, &mesh))
}

/// Registers the functions in `sfr._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MeshNodes>()?;
    m.add_class::<FootingSolution>()?;
    m.add_function(wrap_pyfunction!(moc_half_space, m)?)?;
    m.add_function(wrap_pyfunction!(moc_retaining_wall, m)?)?;
    m.add_function(wrap_pyfunction!(moc_silo, m)?)?;
    m.add_function(wrap_pyfunction!(moc_hopper, m)?)?;
    m.add_function(wrap_pyfunction!(moc_footing, m)?)?;
    m.add_function(wrap_pyfunction!(moc_to_grid, m)?)?;
    m.add_function(wrap_pyfunction!(moc_cauchy, m)?)?;
    m.add_function(wrap_pyfunction!(moc_goursat, m)?)?;
    Ok(())
}
