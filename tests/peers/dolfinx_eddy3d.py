"""FEniCSx (DOLFINx 0.5, complex PETSc) peer of the `em-solve-3d` benchmark.

Solves, on the mesh and cell data that the benchmark writes, the same problem as
em-fem's 3D path (crates/em-fem/src/three_d.rs): the modified vector potential A* on
lowest-order Nedelec elements of the first kind ("N1curl", degree 1),

    (nu curl A, curl v) + (g A, v) + j omega (sigma A, v) = (J_s, v),   n x A = 0 on
    every boundary face,

with g = eps nu0 / l^2 in the non-conducting cells (the gauge regularisation) and 0 in
conductors, and J_s the divergence-free part of the cell-wise source J0: phi in P1
(phi = 0 on the boundary) with (grad phi, grad psi) = (J0, grad psi), J_s = J0 - grad phi.
The Joule power is P = 1/2 omega^2 int sigma |A|^2 (peak phasors).

Input directory (written by the benchmark, little-endian):
  nodes.f64 (n x 3), cells.i64 (m x 4), nu.f64, sigma.f64, gauge.f64 (m each),
  j0.f64 (m x 3), params.json {"frequency": Hz}.
Output: one JSON line on stdout with the unknowns, the Joule power, the wall times
(mesh built to power; assembly; factorisation and solve) and the peak resident memory
summed over the processes (one or more: `mpirun -np N`).

Run it with Debian's interpreter and the complex PETSc:
  PETSC_DIR=/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-complex /usr/bin/python3 \
      dolfinx_eddy3d.py DIR
"""

import json
import resource
import sys
import time

import numpy as np
import ufl
import dolfinx.fem.petsc  # noqa: F401 (fem.petsc)
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc


def read(path):
    """The benchmark's mesh and cell data in `path`."""
    params = json.load(open(f"{path}/params.json"))
    x = np.fromfile(f"{path}/nodes.f64", dtype="<f8").reshape(-1, 3)
    cells = np.fromfile(f"{path}/cells.i64", dtype="<i8").reshape(-1, 4)
    per_cell = {
        k: np.fromfile(f"{path}/{k}.f64", dtype="<f8") for k in ("nu", "sigma", "gauge")
    }
    j0 = np.fromfile(f"{path}/j0.f64", dtype="<f8").reshape(-1, 3)
    return params["frequency"], x, cells, per_cell, j0


def warm_up():
    """The same solve on six tetrahedra of a unit cube, so that the forms' just-in-time
    compilation (cached by FFCx between runs) is not in the timed solve."""
    x = np.array([[i & 1, (i >> 1) & 1, i >> 2] for i in range(8)], dtype=float)
    cells = np.array(
        [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]]
    )
    ones = np.ones(len(cells))
    per_cell = {"nu": ones, "sigma": ones, "gauge": 0.0 * ones}
    j0 = np.tile([1.0, 0.0, 0.0], (len(cells), 1))
    solve(1.0, x, cells, per_cell, j0)


def solve(frequency, x, cells, per_cell, j0):
    """The solve of the module docs; returns the figures of the output line."""
    omega = 2.0 * np.pi * frequency
    t0 = time.perf_counter()
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", ufl.tetrahedron, 1))
    comm = MPI.COMM_WORLD
    if comm.rank != 0:
        # rank 0 hands out the whole mesh; DOLFINx partitions it
        cells, x = np.empty((0, 4), dtype=cells.dtype), np.empty((0, 3))
    msh = mesh.create_mesh(comm, cells, x, domain)
    # DOLFINx reorders (and distributes) the cells: local cell c of msh, owned or
    # ghost, is input cell original[c]
    original = np.asarray(msh.topology.original_cell_index)

    dg0 = fem.FunctionSpace(msh, ("DG", 0))
    coef = {}
    for k, values in per_cell.items():
        f = fem.Function(dg0)
        f.x.array[:] = values[original]
        coef[k] = f
    dg0v = fem.VectorFunctionSpace(msh, ("DG", 0))
    js0 = fem.Function(dg0v)
    js0.x.array[:] = j0[original].reshape(-1)

    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim - 1, tdim)
    boundary = mesh.exterior_facet_indices(msh.topology)

    # the divergence-free part of J0 (a P1 Helmholtz projection)
    p1 = fem.FunctionSpace(msh, ("Lagrange", 1))
    phi, psi = ufl.TrialFunction(p1), ufl.TestFunction(p1)
    bc_p = fem.dirichletbc(
        PETSc.ScalarType(0), fem.locate_dofs_topological(p1, tdim - 1, boundary), p1
    )
    proj = fem.petsc.LinearProblem(
        ufl.inner(ufl.grad(phi), ufl.grad(psi)) * ufl.dx,
        ufl.inner(js0, ufl.grad(psi)) * ufl.dx,
        bcs=[bc_p],
        petsc_options={
            "ksp_type": "cg",
            "pc_type": "gamg",
            "ksp_rtol": 1e-12,
        },
    )
    phi_h = proj.solve()

    v_space = fem.FunctionSpace(msh, ("N1curl", 1))
    a_trial, v = ufl.TrialFunction(v_space), ufl.TestFunction(v_space)
    # ω as a constant, not a literal, so that the warm-up's compiled forms serve
    w = fem.Constant(msh, PETSc.ScalarType(omega))
    a_form = (
        coef["nu"] * ufl.inner(ufl.curl(a_trial), ufl.curl(v))
        + (coef["gauge"] + 1j * w * coef["sigma"]) * ufl.inner(a_trial, v)
    ) * ufl.dx
    l_form = ufl.inner(js0 - ufl.grad(phi_h), v) * ufl.dx
    zero = fem.Function(v_space)
    bc = fem.dirichletbc(zero, fem.locate_dofs_topological(v_space, tdim - 1, boundary))

    t1 = time.perf_counter()
    a_c, l_c = fem.form(a_form), fem.form(l_form)
    mat = fem.petsc.assemble_matrix(a_c, bcs=[bc])
    mat.assemble()
    rhs = fem.petsc.assemble_vector(l_c)
    fem.petsc.apply_lifting(rhs, [a_c], bcs=[[bc]])
    rhs.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    fem.petsc.set_bc(rhs, [bc])
    t2 = time.perf_counter()

    ksp = PETSc.KSP().create(msh.comm)
    ksp.setOperators(mat)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    a_h = fem.Function(v_space)
    ksp.solve(rhs, a_h.vector)
    a_h.x.scatter_forward()
    t3 = time.perf_counter()

    power_form = fem.form(
        0.5 * w * w * coef["sigma"] * ufl.inner(a_h, a_h) * ufl.dx
    )
    power = msh.comm.allreduce(fem.assemble_scalar(power_form), op=MPI.SUM).real
    t4 = time.perf_counter()
    return {
        "edges": v_space.dofmap.index_map.size_global,
        "processes": msh.comm.size,
        "power": power,
        "time_total": t4 - t0,
        "time_assemble": t2 - t1,
        "time_solve": t3 - t2,
        "reason": ksp.getConvergedReason(),
        # the processes' peak resident sets, summed (Linux reports KiB)
        "peak_rss": msh.comm.allreduce(
            1024.0 * resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, op=MPI.SUM
        ),
    }


if __name__ == "__main__":
    data = read(sys.argv[1])
    warm_up()
    result = solve(*data)
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(result))
