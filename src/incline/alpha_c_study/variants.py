"""Which variants of an AlphaCStudy dataset (:mod:`.collect`) differ from its reference in
what: the thickness series (only N and aspect differ; and the series at other option
values, :func:`series`) and the one-option variants, per preparation, an option that
preparation never reads (READ_BY) not counted as a change. The figure
(:mod:`incline.figures.alpha_c_study`), the thickness trend (:mod:`.trend`) and the table
read them from here."""
from __future__ import annotations

#: the options that size a variant's box (the thickness h ~ sqrt(N aspect))
SIZE = ("n_grains", "aspect")

#: per option prefix, the preparations that read it (any other option: all of them)
READ_BY = {"av_": ("AV",), "gg_": ("GG",), "rl_": ("RL", "AV")}
#: options a variant may change besides N and aspect and still be drawn against h (hollow)
THICKNESS_ALSO = ("rl_slices",)


def _read_by(option, prep):
    """Whether preparation ``prep`` reads ``option`` (READ_BY; None: every preparation)."""
    for prefix, preps in READ_BY.items():
        if option.startswith(prefix):
            return prep is None or prep in preps
    return True


def _ran(ds, variant, prep):
    """Whether ``ds`` holds a layer of ``variant`` prepared by ``prep``."""
    return float(ds.n_runs.sel(variant=variant, prep=prep).sum()) > 0


def _diffs(ds, prep):
    """(reference, [(variant, options it changes that prep reads, same N and aspect)])."""
    variants = [str(v) for v in ds.variant.values]
    ref = str(ds.attrs.get("reference") or "") or variants[0]
    varied = [k for k in str(ds.attrs.get("varied", "")).split() if _read_by(k, prep)]

    def opt(k, v):
        return ds[f"option_{k}"].sel(variant=v).values.item()

    out = []
    for v in variants:
        diff = [k for k in varied if str(opt(k, v)) != str(opt(k, ref))]
        same_size = all(ds[k].sel(variant=v).item() == ds[k].sel(variant=ref).item() for k in SIZE)
        out.append((v, diff, same_size))
    return ref, out


def groups(ds, prep=None):
    """(reference, thickness variants, {option: variants changing only it}) of ``ds``, for
    preparation ``prep`` (its unread options ignored, module docstring; only the variants
    with a scan of ``prep``, the reference always) or for all (None)."""
    ref, diffs = _diffs(ds, prep)
    thick, sens = [], {}
    for v, diff, same_size in diffs:
        if prep is not None and v != ref and not _ran(ds, v, prep):
            continue
        if not diff:
            thick.append(v)
        elif len(diff) == 1 and same_size:
            sens.setdefault(diff[0], [ref]).append(v)
    return ref, thick, sens


def series(ds, prep):
    """The thickness series of ``prep`` besides the reference's (:func:`groups`' thickness
    variants and :func:`hollow_thickness`): ``[(label, variants)]``, one per set of option
    values (besides N, aspect and THICKNESS_ALSO) that variants with a scan of ``prep``
    change from the reference alike, where those variants span at least 2 thicknesses
    (:func:`thickness_class`); ``label`` names the options and values ("kn 10000"). E.g.
    the layers at kn = 1e4 at h ~ 12, 24 and 48. Sorted by label."""
    ref, diffs = _diffs(ds, prep)
    found = {}
    for v, diff, _ in diffs:
        key = tuple(k for k in diff if k not in THICKNESS_ALSO)
        if v == ref or not key or not _ran(ds, v, prep):
            continue
        label = ", ".join(f"{k} {_shown(ds[f'option_{k}'].sel(variant=v).values.item())}"
                          for k in key)
        found.setdefault(label, []).append(v)
    return [(label, vs) for label, vs in sorted(found.items())
            if len({thickness_class(ds, v) for v in vs}) >= 2]


def thickness_class(ds, variant):
    """round(N aspect) of ``variant``: the layer's thickness up to a constant (h ~ sqrt(N
    aspect a / phi), a the mean grain area): variants with the same class are one thickness
    (at another period L, e.g. h24 and h24_L2h), whatever their measured h."""
    n, aspect = (float(ds[k].sel(variant=variant)) for k in SIZE)
    return round(n * aspect)


def _shown(value):
    """An option's value as a label shows it: a number in %g, anything else as it is."""
    try:
        return f"{float(value):g}"
    except (TypeError, ValueError):
        return str(value)


def hollow_thickness(ds, prep=None):
    """The variants drawn hollow against h for ``prep``: they change, besides N and aspect,
    only options of THICKNESS_ALSO."""
    return [v for v, diff, _ in _diffs(ds, prep)[1]
            if diff and set(diff) <= set(THICKNESS_ALSO)]
