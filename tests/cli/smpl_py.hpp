#pragma once
// The Python (NumPy, h5py) half of the SMPL tests: writes AMASS / AIST++-layout .npz files and synthetic
// body models independently of declash, and checks what declash wrote. One script, one mode per job.

namespace declash::test {

inline const char* kSmplScript = R"PY(
import sys, os, numpy as np
mode = sys.argv[1]
rng = np.random.default_rng(7)

def small_poses(frames, width, dtype):
    return (rng.standard_normal((frames, width)) * 0.2).astype(dtype)

def make_amass(root):
    os.makedirs(root + '/subject1', exist_ok=True)
    os.makedirs(root + '/subject2/deep', exist_ok=True)
    F = 37
    np.savez_compressed(root + '/subject1/walk_poses.npz', poses=small_poses(F, 156, '<f8'),
        trans=(rng.standard_normal((F, 3)) * 0.1 + [0, 0.9, 0]).astype('<f8'), betas=rng.standard_normal(16),
        gender=np.array('male'), mocap_framerate=np.array(120.0), dmpls=rng.standard_normal((F, 8)),
        extra_int=np.arange(6, dtype='<i4').reshape(2, 3))
    F = 23
    np.savez(root + '/subject2/deep/run_stageii.npz', root_orient=small_poses(F, 3, '<f4'), pose_body=small_poses(F, 63, '<f4'),
        pose_hand=small_poses(F, 90, '<f4'), pose_jaw=small_poses(F, 3, '<f4'), pose_eye=small_poses(F, 6, '<f4'),
        trans=rng.standard_normal((F, 3)).astype('<f4'), betas=rng.standard_normal(10).astype('<f4'),
        gender=np.array('female'), mocap_frame_rate=np.array(60.0), surface_model_type=np.array('smplx'))
    F = 11
    np.savez(root + '/subject2/big_endian_fortran.npz', poses=np.asfortranarray(small_poses(F, 156, '>f4')),
        trans=rng.standard_normal((F, 3)).astype('>f8'), mocap_framerate=np.array(30, dtype='>i8'), raw=np.array(b'abc'),
        flags=np.array([True, False, True]))
    np.savez_compressed(root + '/dance.npz', smpl_poses=small_poses(19, 72, '<f4'),
        smpl_trans=(rng.standard_normal((19, 3)) * 80).astype('<f4'), smpl_scaling=np.array([83.5], dtype='<f4'),
        smpl_loss=np.array(1.5))

def same_npz(a, b):
    x, y = np.load(a), np.load(b)
    assert list(x.files) == list(y.files), (a, x.files, y.files)
    for k in x.files:
        u, v = x[k], y[k]
        assert u.dtype == v.dtype and u.shape == v.shape, (a, k, u.dtype, v.dtype, u.shape, v.shape)
        assert u.tobytes(order='A') == v.tobytes(order='A'), (a, k)
        assert u.ndim < 2 or u.flags.f_contiguous == v.flags.f_contiguous, (a, k)

def compare_trees(src, out):
    n = 0
    for folder, _, files in os.walk(src):
        for f in files:
            if f.endswith('.npz'):
                rel = os.path.relpath(os.path.join(folder, f), src)
                same_npz(os.path.join(src, rel), os.path.join(out, rel))
                n += 1
    print('compared', n)

def quat_to_aa(q):  # q [..., 4] wxyz
    q = q * np.where(q[..., :1] < 0, -1.0, 1.0)
    v = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2 * np.arctan2(v, q[..., :1])
    return q[..., 1:] * np.where(v > 1e-12, angle / np.maximum(v, 1e-300), 2.0)

def aa_to_quat(r):
    a = np.linalg.norm(r, axis=-1, keepdims=True)
    s = np.where(a > 1e-8, np.sin(a / 2) / np.maximum(a, 1e-300), 0.5)
    return np.concatenate([np.cos(a / 2), r * s], axis=-1)

def corpus_to_aist(h5path, out):
    import h5py
    with h5py.File(h5path, 'r') as f:
        q = f['/frames/local_rotation'][...].astype(np.float64)
        if f.attrs['quat_order'] == 'xyzw':
            q = q[..., [3, 0, 1, 2]]
        t = f['/frames/root_translation'][...]
    np.savez(out, smpl_poses=quat_to_aa(q).reshape(len(q), 72), smpl_trans=t * 100.0, smpl_scaling=np.array([100.0]))

def check_repaired_export(src, exported, repaired_h5):
    import h5py
    x, y = np.load(src), np.load(exported)
    for k in x.files:
        if k != 'smpl_poses':
            assert x[k].tobytes() == y[k].tobytes(), k
    a, b = x['smpl_poses'], y['smpl_poses']
    assert a.dtype == b.dtype and a.shape == b.shape
    with h5py.File(repaired_h5, 'r') as f:
        status = f['/stats/frames/status'][...]
        names = [n.decode() if isinstance(n, bytes) else n for n in f['/stats/frames/status'].attrs['names']]
        q = f['/frames/local_rotation'][...].astype(np.float64)
        if f.attrs['quat_order'] == 'xyzw':
            q = q[..., [3, 0, 1, 2]]
    moved = np.isin(status, [names.index('repaired'), names.index('smoothed')])
    changed = (a != b).any(axis=1)
    assert changed.any(), 'nothing changed'
    assert not (changed & ~moved).any(), np.nonzero(changed & ~moved)
    assert (a[:, :3] == b[:, :3]).all(), 'root rotation changed'
    # the written axis-angle is the file's rotation, on the source's hemisphere
    qb = aa_to_quat(b.reshape(-1, 24, 3))
    qa = aa_to_quat(a.reshape(-1, 24, 3))
    err = np.minimum(np.abs(qb - q).max(-1), np.abs(qb + q).max(-1))
    assert err.max() < 1e-5, err.max()
    assert ((qb * qa).sum(-1) > 0).all(), 'hemisphere flipped'
    print('changed frames', changed.sum(), 'of', len(a))

def make_body_model(path, clips_dir):
    V, B = 40, 4
    v = rng.standard_normal((V, 3)) * 0.3
    dirs = rng.standard_normal((V, 3, B)) * 0.02
    reg = np.abs(rng.standard_normal((24, V)))
    reg[reg < 0.8] = 0
    reg[:, 0] += 0.01
    reg /= reg.sum(1, keepdims=True)
    parents = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]
    tree = np.array([[4294967295] + parents[1:], list(range(24))], dtype='<u4')
    np.savez(path, v_template=v, shapedirs=dirs, J_regressor=reg, kintree_table=tree, f=np.zeros((2, 3), dtype='<u4'))
    os.makedirs(clips_dir, exist_ok=True)
    for name, scale in (('tall', 2.0), ('short', -1.5)):
        betas = np.full(16, scale)
        np.savez(clips_dir + '/' + name + '.npz', poses=small_poses(5, 156, '<f8'), trans=np.zeros((5, 3)),
            betas=betas, gender=np.array('neutral'), mocap_framerate=np.array(100.0))

def check_offsets(model, clips_dir, h5path):
    import h5py
    m = np.load(model)
    with h5py.File(h5path, 'r') as f:
        names = [n.decode() if isinstance(n, bytes) else n for n in f['/clips/name'][...]]
        got = f['/clips/local_translation'][...]
        root = f['/frames/root_translation'][...]
        starts = f['/clips/start'][...]
    parents = m['kintree_table'][0].astype(np.int64)
    for k, name in enumerate(names):
        betas = np.load(clips_dir + '/' + name + '.npz')['betas'][:4]
        J = m['J_regressor'] @ (m['v_template'] + m['shapedirs'] @ betas)
        want = J.copy()
        want[1:] = J[1:] - J[parents[1:]]
        assert np.abs(got[k] - want).max() < 1e-6, (name, np.abs(got[k] - want).max())
        assert np.abs(root[starts[k]] - J[0]).max() < 1e-6, name  # trans 0: the pelvis at its rest place
    print('offsets ok', len(names))

def make_bad(root):
    os.makedirs(root, exist_ok=True)
    good = dict(poses=small_poses(4, 156, '<f8'), trans=np.zeros((4, 3)), mocap_framerate=np.array(120.0))
    np.savez(root + '/a_good.npz', **good)
    np.savez(root + '/b_width.npz', **dict(good, poses=small_poses(4, 150, '<f8')))
    nan = good['poses'].copy(); nan[2, 7] = np.nan
    np.savez(root + '/c_nan.npz', **dict(good, poses=nan))
    np.savez(root + '/d_fps0.npz', **dict(good, mocap_framerate=np.array(0.0)))
    np.savez(root + '/e_truncated.npz', **good)
    with open(root + '/e_truncated.npz', 'r+b') as f:
        f.truncate(os.path.getsize(root + '/e_truncated.npz') // 2)
    np.savez(root + '/f_object.npz', **dict(good, gender=np.array([{'x': 1}], dtype=object)))

if mode == 'amass': make_amass(sys.argv[2])
elif mode == 'compare': compare_trees(sys.argv[2], sys.argv[3])
elif mode == 'to_aist': corpus_to_aist(sys.argv[2], sys.argv[3])
elif mode == 'check_repaired': check_repaired_export(sys.argv[2], sys.argv[3], sys.argv[4])
elif mode == 'body_model': make_body_model(sys.argv[2], sys.argv[3])
elif mode == 'check_offsets': check_offsets(sys.argv[2], sys.argv[3], sys.argv[4])
elif mode == 'bad': make_bad(sys.argv[2])
)PY";

}  // namespace declash::test
