//! The method of characteristics in the axisymmetric frame (theory §9.2, "Method of
//! characteristics"): the smooth active cylinder, a rough cylinder against the
//! conservative march in the same frame, and the planar path.

use super::lattice::{march, End, March, WallEnd};
use super::*;
use crate::mesh::Frame;
use crate::stress::marching::{march_bin, BinParams, MarchOptions};
use std::f64::consts::FRAC_PI_2;

/// A cylinder of radius `rad` from the axis: level free surface `y = top` with principal
/// surcharge `q`, `n + 1` surface nodes, the axis as a smooth wall at `x = 0` (`psi = pi/2`)
/// and a wall of friction `phi_w` (rad) at `x = rad` holding the material up (active).
fn cylinder(moc: &Moc, rad: f64, top: f64, q: f64, phi_w: f64, n: usize, y_min: f64) -> Result<CharMesh> {
    let mat = moc.mat;
    let load = SurfaceLoad { sigma_n: q, obliquity: 0.0 };
    let data = (0..=n)
        .map(|i| moc.traction_node(rad * i as f64 / n as f64, top, -FRAC_PI_2, load, Branch::Active))
        .collect::<Result<Vec<_>>>()?;
    let axis = Wall::new(&mat, (0.0, top), 0.0, 0.0, Branch::Active, 1.0)?;
    let wall = Wall::new(&mat, (rad, top), PI, phi_w, Branch::Active, -1.0)?;
    let end = |w| End { fan_to: None, wall: Some(WallEnd { wall: w, max_len: f64::INFINITY }), corner_jump: false };
    let mut spec = March {
        data,
        inward: (0.0, -1.0),
        first: end(axis),
        last: end(wall),
        fan_density: 40.0,
        y_min,
        max_nodes: MAX_NODES,
    };
    match march(moc, &spec) {
        Err(SfrError::InvalidParameter { name: "data", .. }) => {
            spec.data.reverse();
            std::mem::swap(&mut spec.first, &mut spec.last);
            march(moc, &spec)
        }
        r => r,
    }
}

#[test]
fn smooth_cylinder_from_a_level_surface_is_the_active_state_to_round_off() {
    let mat = MohrCoulomb { phi: 30f64.to_radians() };
    let s = mat.s();
    let moc = Moc::new(mat, (0.0, -1.0)).unwrap().axisymmetric(HoopClosure::Active);
    assert_eq!(moc.frame, Frame::Axisymmetric);
    for q in [0.0, 2.0] {
        let (rad, top) = (10.0, 30.0);
        let mesh = cylinder(&moc, rad, top, q, 0.0, 20, 0.0).unwrap();
        let (mut ep, mut eq, mut eh) = (0.0f64, 0.0f64, 0.0f64);
        let mut on_axis = 0;
        for nd in &mesh.nodes {
            let exact = (top + q - nd.y) / (1.0 + s);
            ep = ep.max((nd.p - exact).abs() / exact.max(1.0));
            eq = eq.max((nd.psi - unwrap_pi(FRAC_PI_2, nd.psi)).abs());
            if let Some(h) = moc.hoop(nd).unwrap() {
                eh = eh.max(h.x.abs().max(h.y.abs()) / nd.p.max(1.0));
            } else {
                on_axis += 1;
            }
        }
        let ymin = mesh.nodes.iter().map(|n| n.y).fold(f64::INFINITY, f64::min);
        eprintln!(
            "axisymmetric MoC smooth cylinder q={q}: {} nodes ({on_axis} on the axis), reached y = {ymin:.3}, \
             max |p - exact|/p = {ep:.2e}, max |psi - pi/2| = {eq:.2e}, max |hoop force|/p = {eh:.2e}",
            mesh.len()
        );
        assert!(on_axis > 10 && ymin < 0.0);
        assert!(ep < 1e-12 && eq < 1e-13 && eh < 1e-13, "{ep} {eq} {eh}");
    }
}

/// Wall normal stress of a characteristic mesh at the wall `x = rad`, linear in `y`
/// between the wall nodes.
fn wall_sigma_n(mesh: &CharMesh, mat: &MohrCoulomb, rad: f64, y: f64) -> f64 {
    let mut w: Vec<(f64, f64)> = mesh
        .nodes
        .iter()
        .zip(&mesh.kind)
        .filter(|(n, k)| **k == NodeKind::Wall && (n.x - rad).abs() < 1e-9)
        .map(|(n, _)| (n.y, mat.sigma(n.p, n.psi).0))
        .collect();
    w.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = w.partition_point(|v| v.0 < y);
    assert!(k > 0 && k < w.len(), "y = {y} outside the wall nodes");
    let ((y0, s0), (y1, s1)) = (w[k - 1], w[k]);
    s0 + (s1 - s0) * (y - y0) / (y1 - y0)
}

/// A rough cylinder (`phi = 30`, `phi_w = 20` deg, radius 10, surcharge 5) by the
/// axisymmetric MoC (`n + 1` surface nodes) and the axisymmetric march (`nx` cells): the
/// largest relative difference of the wall normal stress at the march's rows of depth
/// `zeta` in `[2, 6]` (below the corner fan's neighbourhood, above the crossing of the
/// characteristics), and the same for the planar MoC (for scale: the hoop terms' effect).
fn rough_cylinder_gaps(n: usize, nx: usize) -> (f64, f64) {
    let (phi, phi_w, rad, top, q) = (30.0f64, 20.0f64, 10.0, 20.0, 5.0);
    let mat = MohrCoulomb { phi: phi.to_radians() };
    let planar = Moc::new(mat, (0.0, -1.0)).unwrap();
    let axi = planar.axisymmetric(HoopClosure::Active);
    let y_min = top - 8.0;
    let mesh = cylinder(&axi, rad, top, q, phi_w.to_radians(), n, y_min).unwrap();
    let mesh_pl = cylinder(&planar, rad, top, q, phi_w.to_radians(), n, y_min).unwrap();
    let sol = march_bin(&BinParams {
        phi_deg: phi,
        phi_w_deg: phi_w,
        width: 2.0 * rad,
        height: top,
        surcharge: q,
        opts: MarchOptions { nx, ..MarchOptions::default() },
        frame: Frame::Axisymmetric,
        closure: HoopClosure::Active,
    })
    .unwrap();
    let (mut d_axi, mut d_pl) = (0.0f64, 0.0f64);
    let mut rows = 0;
    for (row, &zeta) in sol.zeta.iter().enumerate() {
        if !(2.0..=6.0).contains(&zeta) {
            continue;
        }
        rows += 1;
        let sm = sol.wall[row].sigma_n_right;
        let y = top - zeta;
        d_axi = d_axi.max((wall_sigma_n(&mesh, &mat, rad, y) - sm).abs() / sm);
        d_pl = d_pl.max((wall_sigma_n(&mesh_pl, &mat, rad, y) - sm).abs() / sm);
    }
    assert!(rows > 10, "{rows} rows compared");
    (d_axi, d_pl)
}

#[test]
fn rough_cylinder_agrees_with_the_axisymmetric_march() {
    // the MoC converges fast (wall sigma_n at depth 2, 4, 6 moves by < 1e-5 relative from
    // n = 80 to 160): it is the reference, and the march converges to it
    let coarse = rough_cylinder_gaps(160, 80);
    let fine = rough_cylinder_gaps(160, 320);
    let order = (coarse.0 / fine.0).log(4.0);
    eprintln!(
        "rough cylinder (phi 30, phi_w 20, R 10, q 5), wall sigma_n at depths 2..6: MoC(axi, n = 160) vs march(axi) max \
         rel difference {:.3e} (nx = 80) -> {:.3e} (nx = 320), observed order {order:.2}; planar MoC vs march(axi) \
         {:.3e} -> {:.3e}",
        coarse.0, fine.0, coarse.1, fine.1
    );
    // the hoop terms matter: the planar characteristics are far from the axisymmetric march
    assert!(fine.1 > 20.0 * fine.0, "{fine:?}");
    assert!(fine.0 < 0.5 * coarse.0 && fine.0 < 2e-4, "{coarse:?} {fine:?}");
}

#[test]
fn planar_frame_is_the_default_and_far_from_the_axis_the_hoop_terms_fade() {
    let mat = MohrCoulomb { phi: 30f64.to_radians() };
    let planar = Moc::new(mat, (0.0, -1.0)).unwrap();
    assert_eq!(planar.frame, Frame::Planar);
    // an interior node far from the axis tends to the planar one as 1/r
    let a = Node { x: 0.6, y: 0.0, p: 2.0, psi: 1.3 };
    let b = Node { x: 0.0, y: 0.1, p: 2.1, psi: 1.25 };
    let pl = planar.interior(&a, &b).unwrap().node;
    let mut gaps = Vec::new();
    for r0 in [1e2, 1e3, 1e4] {
        let shift = |n: &Node| Node { x: n.x + r0, ..*n };
        let ax = planar.axisymmetric(HoopClosure::Active).interior(&shift(&a), &shift(&b)).unwrap().node;
        gaps.push((ax.p - pl.p).abs() + (ax.psi - pl.psi).abs());
    }
    eprintln!("interior node at r0 = 1e2, 1e3, 1e4 against the planar one: {gaps:?}");
    assert!(gaps[0] > 1e-6 && gaps[1] < 0.2 * gaps[0] && gaps[2] < 0.2 * gaps[1], "{gaps:?}");
    // a node at r < 0 is refused in the axisymmetric frame
    let c = Node { x: -1.0, ..a };
    assert!(planar.axisymmetric(HoopClosure::Active).interior(&c, &b).is_err());
    assert!(planar.interior(&c, &b).is_ok());
}
