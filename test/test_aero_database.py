"""AeroDatabase: validation, file format, interpolation, clamping, phi' folding.

References are analytic: a table sampled from a function that is linear in each axis is
reproduced exactly by trilinear interpolation, and the four-fin symmetry rules are
written out below.
"""
import json
import math
import zipfile

import numpy as np
import pytest

from aerobee_sim.vehicle.aero.database import (COEFFICIENT_KEYS, AeroCoefficients,
                                               AeroDatabase, AeroDataError)

MACH = np.array([0.0, 0.5, 1.0, 2.0, 5.0, 10.0])
ALPHA = np.array([0.0, 2.0, 5.0, 10.0, 30.0, 90.0, 150.0, 180.0])
PHI = np.array([0.0, 15.0, 22.5, 30.0, 45.0])
ODD = ('cy', 'cln', 'cll')


def trilinear_field(seed):
    """f = (1 + a M)(2 + b alpha)(3 + c phi): linear in each axis, so exact under trilinear."""
    a, b, c = 0.1 * seed, 0.01 * seed, 0.02 * seed
    return lambda m, al, ph: (1 + a * m) * (2 + b * al) * (3 + c * ph)


def make_arrays(**override):
    m, al, ph = np.meshgrid(MACH, ALPHA, PHI, indexing='ij')
    coeffs = {k: trilinear_field(n + 1)(m, al, ph) for n, k in enumerate(COEFFICIENT_KEYS)}
    coeffs.update(override)
    return coeffs


def make_db(coeffs=None, **kw):
    args = dict(sref_m2=0.114, lref_m=0.381, x_ref_m=0.0, source='test table',
                metadata={'note': 'unit test'})
    args.update(kw)
    return AeroDatabase.from_arrays(MACH, ALPHA, PHI, coeffs or make_arrays(), **args)


# ---------------------------------------------------------------- validation
def test_from_arrays_missing_key_names_it():
    coeffs = make_arrays()
    del coeffs['cllp']
    with pytest.raises(AeroDataError, match="cllp"):
        make_db(coeffs)


def test_from_arrays_unknown_key_names_it():
    with pytest.raises(AeroDataError, match="cmq_total"):
        make_db(make_arrays(cmq_total=np.zeros((6, 8, 5))))


def test_from_arrays_wrong_shape_names_key():
    with pytest.raises(AeroDataError, match=r"'cm'.*shape \(6, 8, 4\)"):
        make_db(make_arrays(cm=np.zeros((6, 8, 4))))


def test_from_arrays_nan_names_key_and_point():
    cn = make_arrays()['cn'].copy()
    cn[3, 2, 1] = np.nan
    with pytest.raises(AeroDataError, match=r"'cn'.*\(3, 2, 1\).*mach 2\.0"):
        make_db(make_arrays(cn=cn))


@pytest.mark.parametrize('axis, values, message', [
    ('mach', [0.0, 1.0, 1.0, 2.0, 5.0, 10.0], 'not strictly increasing'),
    ('mach', [-0.5, 0.5, 1.0, 2.0, 5.0, 10.0], '>= 0'),
    ('alpha_deg', [0.0, 2.0, 5.0, 10.0, 30.0, 60.0, 89.0, 90.0], 'must reach 180'),
    ('alpha_deg', [1.0, 2.0, 5.0, 10.0, 30.0, 90.0, 150.0, 180.0], 'must start at 0'),
    ('phi_deg', [0.0, 10.0, 20.0, 30.0, 40.0], 'must reach 45'),
    ('phi_deg', [0.0, 15.0, np.inf, 30.0, 45.0], 'non-finite'),
])
def test_from_arrays_bad_axis_names_axis(axis, values, message):
    axes = {'mach': MACH, 'alpha_deg': ALPHA, 'phi_deg': PHI}
    axes[axis] = np.array(values)
    with pytest.raises(AeroDataError, match=rf"'{axis}'.*{message}"):
        AeroDatabase.from_arrays(axes['mach'], axes['alpha_deg'], axes['phi_deg'],
                                 make_arrays(), sref_m2=0.114, lref_m=0.381, x_ref_m=0.0,
                                 source='t')


def test_from_arrays_nonpositive_reference_area_names_it():
    with pytest.raises(AeroDataError, match='sref_m2'):
        make_db(sref_m2=0.0)


# ---------------------------------------------------------------- file format
def test_save_load_round_trip_preserves_everything(tmp_path):
    db = make_db()
    path = tmp_path / 'db.npz'
    db.save(path)
    back = AeroDatabase.load(path)
    for key in COEFFICIENT_KEYS:
        np.testing.assert_array_equal(back.coefficient(key), db.coefficient(key))
    np.testing.assert_array_equal(back.mach, MACH)
    np.testing.assert_array_equal(back.alpha_deg, ALPHA)
    np.testing.assert_array_equal(back.phi_deg, PHI)
    assert (back.sref_m2, back.lref_m, back.x_ref_m) == (0.114, 0.381, 0.0)
    assert back.source == 'test table' and back.metadata == {'note': 'unit test'}
    assert back.lookup(1.3, 0.4, 0.2, False) == db.lookup(1.3, 0.4, 0.2, False)


def test_save_twice_gives_identical_bytes(tmp_path):
    db = make_db()
    db.save(tmp_path / 'a.npz')
    db.save(tmp_path / 'b.npz')
    assert (tmp_path / 'a.npz').read_bytes() == (tmp_path / 'b.npz').read_bytes()


def _rewrite_member(src, dst, name, array):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, 'w') as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == name + '.npy':
                import io
                buf = io.BytesIO()
                np.lib.format.write_array(buf, np.asarray(array))
                data = buf.getvalue()
            zout.writestr(info.filename, data)


def test_load_wrong_units_names_key(tmp_path):
    make_db().save(tmp_path / 'a.npz')
    units = {'mach': '1', 'alpha_deg': 'deg', 'phi_deg': 'deg', 'sref_m2': 'ft^2'}
    _rewrite_member(tmp_path / 'a.npz', tmp_path / 'b.npz', 'units_json',
                    np.array(json.dumps(units)))
    with pytest.raises(AeroDataError, match="sref_m2"):
        AeroDatabase.load(tmp_path / 'b.npz')


def test_load_other_format_version_is_refused(tmp_path):
    make_db().save(tmp_path / 'a.npz')
    _rewrite_member(tmp_path / 'a.npz', tmp_path / 'b.npz', 'format_version',
                    np.array(2, dtype=np.int64))
    with pytest.raises(AeroDataError, match="format_version"):
        AeroDatabase.load(tmp_path / 'b.npz')


def test_load_missing_coefficient_names_key(tmp_path):
    make_db().save(tmp_path / 'a.npz')
    with zipfile.ZipFile(tmp_path / 'a.npz') as zin, \
            zipfile.ZipFile(tmp_path / 'b.npz', 'w') as zout:
        for info in zin.infolist():
            if info.filename != 'cll_delta.npy':
                zout.writestr(info.filename, zin.read(info.filename))
    with pytest.raises(AeroDataError, match="cll_delta"):
        AeroDatabase.load(tmp_path / 'b.npz')


def test_load_not_an_npz_is_a_clear_error(tmp_path):
    (tmp_path / 'x.npz').write_text('not a zip')
    with pytest.raises(AeroDataError, match='x.npz'):
        AeroDatabase.load(tmp_path / 'x.npz')


# ---------------------------------------------------------------- look-up
@pytest.mark.parametrize('mach, alpha_deg, phi_deg', [
    (0.0, 0.0, 0.0), (0.73, 3.3, 7.0), (1.5, 47.0, 33.0), (7.7, 170.0, 44.0), (10.0, 180.0, 45.0)])
def test_lookup_reproduces_trilinear_field_exactly(mach, alpha_deg, phi_deg):
    db = make_db()
    c = db.lookup(mach, math.radians(alpha_deg), math.radians(phi_deg), True)
    off = db.lookup(mach, math.radians(alpha_deg), math.radians(phi_deg), False)
    for n, key in enumerate(COEFFICIENT_KEYS):
        expected = trilinear_field(n + 1)(mach, alpha_deg, phi_deg)
        if key == 'ca_on':
            got = c.ca
        elif key == 'ca_off':
            got = off.ca
        else:
            got = getattr(c, key)
        assert got == pytest.approx(expected, rel=1e-12), key


def test_lookup_mach_outside_grid_clamps_and_is_reported_out_of_range():
    db = make_db()
    inside = db.lookup(10.0, 0.3, 0.1, True)
    assert not db.out_of_range(10.0, 0.3)
    above = db.lookup(14.0, 0.3, 0.1, True)
    assert db.out_of_range(14.0, 0.3) and db.out_of_range(-0.1, 0.3)
    assert above == inside
    assert db.lookup(-0.1, 0.3, 0.1, True) == db.lookup(db.mach[0], 0.3, 0.1, True)


def test_lookup_is_pure_nothing_leaks_between_runs():
    # A clamped look-up once must not change what a later clean look-up reports or returns.
    db = make_db()
    before = db.lookup(1.0, 0.3, 0.1, True)
    db.lookup(14.0, 0.3, 0.1, True)
    assert db.lookup(1.0, 0.3, 0.1, True) == before
    assert not hasattr(db, 'clamp_count')


def test_lookup_alpha_round_off_past_pi_is_not_out_of_range():
    db = make_db()
    assert not db.out_of_range(1.0, math.pi + 1e-12)
    assert db.out_of_range(1.0, math.pi + 0.01)


def test_database_pickles_small_and_looks_up_the_same_after(tmp_path):
    import pickle
    import shutil
    from aerobee_sim.paths import config_dir
    src = config_dir() / 'aero' / 'aerobee_150a.npz'
    db = AeroDatabase.load(src)
    blob = pickle.dumps(db)
    assert len(blob) < 2000                  # a file's database travels as path + hash
    in_memory = make_db()
    arrays = sum(in_memory.coefficient(k).nbytes for k in COEFFICIENT_KEYS)
    for mach in (0.3, 1.1, 2.5, 4.0):            # cells built by look-ups do not travel either
        in_memory.lookup(mach, 0.2, 0.3, True)
    blob_mem = pickle.dumps(in_memory)
    assert len(blob_mem) < 1.5 * arrays + 5000   # the arrays, not the look-up's tables
    args_list = ((0.5, 0.1, 0.2, True), (3.2, 1.0, 0.7, False), (11.0, 3.0, 2.0, True))
    for original, back in ((db, pickle.loads(blob)), (in_memory, pickle.loads(blob_mem))):
        for args in args_list:
            assert back.lookup(*args) == original.lookup(*args)
    # a file that changed between pickling and unpickling is refused
    copy = tmp_path / 'db.npz'
    shutil.copy(src, copy)
    blob_copy = pickle.dumps(AeroDatabase.load(copy))
    copy.write_bytes(copy.read_bytes() + b'x')
    with pytest.raises(AeroDataError, match='changed since'):
        pickle.loads(blob_copy)


def test_lookup_nan_raises_naming_arguments():
    with pytest.raises(ValueError, match='NaN'):
        make_db().lookup(float('nan'), 0.1, 0.0, True)


def test_lookup_phi_fold_period_and_mirror_signs():
    # A table odd in phi' about 0 and 45 deg for cy/cln/cll (sin 4 phi'), even for the rest
    # (cos 4 phi'), as four fins at 90 deg spacing require; every fold must reproduce it.
    m, al, ph = np.meshgrid(MACH, ALPHA, np.linspace(0.0, 45.0, 46), indexing='ij')
    r = np.radians(ph)
    coeffs = {k: (np.sin(4 * r) if k in ODD else 2.0 + np.cos(4 * r)) * (1.0 + al / 180.0)
              for k in COEFFICIENT_KEYS}
    db = AeroDatabase.from_arrays(MACH, ALPHA, np.linspace(0.0, 45.0, 46), coeffs,
                                  sref_m2=1.0, lref_m=1.0, x_ref_m=0.0, source='fold')
    ref = db.lookup(2.0, math.radians(30.0), math.radians(10.0), True)
    # phi' -> phi' + 90 k keeps everything; phi' -> -phi' and 90 - phi' flip the odd terms.
    for phi_deg, sign in ((100.0, 1), (190.0, 1), (-350.0, 1), (80.0, -1), (-10.0, -1),
                          (170.0, -1)):
        c = db.lookup(2.0, math.radians(30.0), math.radians(phi_deg), True)
        for name in AeroCoefficients._fields:
            expected = getattr(ref, name) * (sign if name in ODD else 1)
            assert getattr(c, name) == pytest.approx(expected, abs=1e-12), (phi_deg, name)
    # and the folded value is the analytic one: sin(4*10 deg) * (1 + 30/180)
    assert ref.cy == pytest.approx(math.sin(math.radians(40.0)) * (7.0 / 6.0), rel=2e-3)


def test_pitch_damping_moves_quadratic_to_cg():
    # Two loads: D = 3 at xi = 10 and D = 1 at xi = 2 (xi = x/d, d = 0.381 m).
    # Cmq(xi_cg) = -2 [3 (10 - xi)^2 + 1 (2 - xi)^2]; at x_cg = 6 * 0.381 m: -2 (48 + 16) = -128.
    a0 = -2 * (3 * 10 ** 2 + 1 * 2 ** 2)
    a1 = 4 * (3 * 10 + 1 * 2)
    a2 = -2 * (3 + 1)
    coeffs = make_arrays(cmq_a0=np.full((6, 8, 5), float(a0)), cmq_a1=np.full((6, 8, 5), float(a1)),
                         cmq_a2=np.full((6, 8, 5), float(a2)))
    db = make_db(coeffs)
    c = db.lookup(0.5, 0.0, 0.0, True)
    assert db.pitch_damping(c, 6 * 0.381) == pytest.approx(-128.0, rel=1e-12)
    # The damping is least negative at the load-weighted centroid xi = (30 + 2)/4 = 8.
    assert db.pitch_damping(c, 8 * 0.381) == pytest.approx(-2 * (3 * 4 + 36), rel=1e-12)
