//! Convergence of P1 and P2 Lagrange elements on a manufactured Poisson problem.
//!
//! `−Δu = f` on the unit square with `u = sin(πx)·sin(πy)`, so `f = 2π²·u` and `u = 0`
//! on the whole boundary. For each mesh of `n × n` squares (two triangles each) the
//! program assembles, solves with sparse Cholesky and measures the L² error
//! `‖u_h − u‖ = (∫ (u_h − u)² dx)^½` with a degree-8 Gauss rule on every cell. A priori
//! (e.g. Ern & Guermond 2004, Thm. 3.18 with the Aubin–Nitsche argument) the error falls
//! as `h^(k+1)` for P_k: the observed orders printed should approach 2 and 3.
//!
//! `cargo run --release -p fem-core --example poisson_convergence` (about a second).

use fem_core::locate::{Location, eval_at};
use fem_core::{
    FemError, FnField, FunctionSpace, LinearSolver, Order, SolverOptions, assembly, generate,
    quadrature,
};
use std::f64::consts::PI;
use std::sync::Arc;

fn exact(x: f64, y: f64) -> f64 {
    (PI * x).sin() * (PI * y).sin()
}

/// Solves on an `n × n` mesh of order `order`; returns (DOFs, L² error).
fn solve(n: usize, order: Order) -> Result<(usize, f64), FemError> {
    let mesh = Arc::new(generate::rectangle([0.0, 0.0], [1.0, 1.0], [n, n], None)?);
    let space = FunctionSpace::new(mesh.clone(), order);
    let mut k = assembly::stiffness(&space, |_region, _x| 1.0)?;
    let f = FnField(|p: &nalgebra::Point3<f64>, _t: f64| 2.0 * PI * PI * exact(p.x, p.y));
    let mut b = assembly::load(&space, &f, 0.0)?;
    let mut fixed = vec![false; space.n_dofs()];
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        for d in space.boundary_dofs(tag) {
            fixed[d] = true;
            b[d] = 0.0;
        }
    }
    k.eliminate(&fixed);
    let u = LinearSolver::new(&k, SolverOptions::default())?.solve(&b)?;

    let rule = quadrature::triangle(8);
    let mut e2 = 0.0;
    for c in 0..mesh.n_cells() {
        let g = space.geometry(c);
        for (xi, w) in rule.points.iter().zip(&rule.weights) {
            let p = g.map(xi);
            let uh = eval_at(&space, &u, &Location { cell: c, xi: *xi });
            e2 += w * g.det * (uh - exact(p.x, p.y)).powi(2);
        }
    }
    Ok((space.n_dofs(), e2.sqrt()))
}

fn main() -> Result<(), FemError> {
    for order in [Order::P1, Order::P2] {
        println!("{order:?}:   n    DOFs    L2 error    order");
        let mut last: Option<f64> = None;
        for n in [4, 8, 16, 32, 64] {
            let (dofs, err) = solve(n, order)?;
            // halving h: order = log2(e(h) / e(h/2))
            let rate = last.map_or(String::from("-"), |e| format!("{:.2}", (e / err).log2()));
            println!("     {n:4} {dofs:7} {err:11.3e}    {rate}");
            last = Some(err);
        }
    }
    Ok(())
}
