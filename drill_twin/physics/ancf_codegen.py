"""Developer tool: derives the ANCF energy density (paper eq. 11) and its exact gradient and Hessian
with SymPy and prints numba-ready Python for drill_twin/physics/ancf_element.py.

Not imported at run time (SymPy is not a dependency). Regenerate with
`PYTHONPATH=<dir with sympy> python -m drill_twin.physics.ancf_codegen > /tmp/gen.py` and paste the output
between the GENERATED markers of ancf_element.py.

Local variables of the density per unit reference length: a = r' (3), b = r'' (3), p = twist angle phi,
dp = phi'. Twist is measured from the frame carried from the string's reference tangent t0 (director m0) onto
the current tangent t by the smallest rotation (Rodrigues); its geometric twist rate is
tau = -t0.(a x b) / (|a| (|a| + t0.a)), regular unless t = -t0. Strain measures (per reference length):
eps = |a| - 1, k1 = dp + tau, curvature vector kappa = a x b / |a|^2, k2 = kappa.m, k3 = kappa.n.
"""
import sympy as sp


def _vec(name):
    return sp.Matrix(sp.symbols(f"{name}0 {name}1 {name}2", real=True))


def densities():
    a, b = _vec("a"), _vec("b")
    p, dp = sp.symbols("p dp", real=True)
    t0, m0 = _vec("t0"), _vec("m0")
    EA, GJ, EI, EIm, EIn, er, k1r, k2r, k3r = sp.symbols("EA GJ EI EIm EIn er k1r k2r k3r", real=True)
    aa = (a.T * a)[0]
    ell = sp.sqrt(aa)
    axb = a.cross(b)
    eps = ell - 1
    tau = -(t0.T * axb)[0] / (ell * (ell + (t0.T * a)[0]))
    k1 = dp + tau
    x = list(a) + list(b) + [p, dp]
    # isotropic bending, straight stress-free shape: frame-free |kappa|^2 (drill pipe)
    kap2 = (axb.T * axb)[0] / aa**2
    e_iso = (EA * (eps - er) ** 2 + GJ * (k1 - k1r) ** 2 + EI * kap2) / 2
    # general: bending components in the material frame, reference curvatures subtracted
    t = a / ell
    c = (t0.T * t)[0]
    mr = m0 - ((m0.T * t)[0] / (1 + c)) * (t0 + t)
    nr = t.cross(mr)
    m = sp.cos(p) * mr + sp.sin(p) * nr
    n = t.cross(m)
    kap = axb / aa
    k2 = (kap.T * m)[0]
    k3 = (kap.T * n)[0]
    e_gen = (EA * (eps - er) ** 2 + GJ * (k1 - k1r) ** 2 + EIm * (k2 - k2r) ** 2 + EIn * (k3 - k3r) ** 2) / 2
    strains = [eps, k1, k2, k3]
    return x, e_iso, e_gen, strains


def _emit(name, args, exprs, outs):
    """Print a numba function computing exprs into outs (strings like 'g[0]') after CSE."""
    repl, red = sp.cse(exprs, symbols=sp.numbered_symbols("z"), optimizations="basic")
    lines = ['@njit(cache=True, error_model="numpy")', f"def {name}({', '.join(args)}):"]
    for s, e in repl:
        lines.append(f"    {s} = {sp.pycode(e)}")
    for o, e in zip(outs, red):
        lines.append(f"    {o} = {sp.pycode(e)}")
    lines.append("    return 0.0")
    return "\n".join(lines).replace("math.", "")


def main():
    x, e_iso, e_gen, strains = densities()
    names = [str(v) for v in x]
    for tag, e, pars in (
        ("iso", e_iso, "t00 t01 t02 EA GJ EI er k1r"),
        ("gen", e_gen, "t00 t01 t02 m00 m01 m02 EA GJ EIm EIn er k1r k2r k3r"),
    ):
        grad = [sp.diff(e, v) for v in x]
        args = names + pars.split()
        print(_emit(f"_grad_{tag}", args + ["g"], grad, [f"g[{i}]" for i in range(8)]))
        print()
        hess, outs = [], []
        for i in range(8):
            for j in range(i, 8):
                hess.append(sp.diff(grad[i], x[j]))
                outs.append(f"H[{i}, {j}]")
        print(_emit(f"_hess_{tag}", args + ["g", "H"], grad + hess, [f"g[{i}]" for i in range(8)] + outs))
        print()
    print(_emit("_strains_gen", names + "t00 t01 t02 m00 m01 m02".split() + ["s"], strains,
                [f"s[{i}]" for i in range(4)]))


if __name__ == "__main__":
    main()
