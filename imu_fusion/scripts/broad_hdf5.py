"""BROAD trial (HDF5) reading shared by broad_eval, broad_to_flat and broad_to_bag.

The C++ side of the stack has no HDF5 library, so trials are converted once into a
flat little-endian binary ("BRDFLAT1", uint64 N, double rate, N x 14 doubles:
gyr[3] acc[3] mag[3] opt_quat[4] movement) that broad_eval_core and the gtests read.
"""
import hashlib
import os
import struct
import tempfile

import h5py
import numpy as np


def load(path):
    """Returns dict with gyr, acc, mag (uT), quat (w,x,y,z), movement (bool), rate, name."""
    with h5py.File(path, 'r') as f:
        d = dict(
            gyr=np.asarray(f['imu_gyr'], float),
            acc=np.asarray(f['imu_acc'], float),
            mag=np.asarray(f['imu_mag'], float),
            quat=np.asarray(f['opt_quat'], float),
            movement=np.asarray(f['movement']).astype(bool),
            rate=float(f.attrs['sampling_rate']),
        )
    d['name'] = os.path.splitext(os.path.basename(path))[0]
    return d


def write_flat(trial, out_path):
    n = trial['gyr'].shape[0]
    rows = np.column_stack([trial['gyr'], trial['acc'], trial['mag'], trial['quat'],
                            trial['movement'].astype(float)]).astype('<f8')
    tmp = out_path + '.tmp%d' % os.getpid()
    with open(tmp, 'wb') as f:
        f.write(b'BRDFLAT1')
        f.write(struct.pack('<Qd', n, trial['rate']))
        f.write(rows.tobytes())
    os.replace(tmp, out_path)


def cached_flat(path, cache_dir=None):
    """Converts path into a flat file in cache_dir (once per file content) and returns it."""
    if cache_dir is None:
        cache_dir = os.environ.get('BROAD_FLAT_CACHE',
                                   os.path.join(tempfile.gettempdir(), 'imu_fusion_broad_flat'))
    os.makedirs(cache_dir, exist_ok=True)
    st = os.stat(path)
    key = hashlib.sha1(('%s|%d|%d' % (os.path.abspath(path), st.st_size, st.st_mtime_ns)).encode()).hexdigest()[:12]
    name = os.path.splitext(os.path.basename(path))[0]
    out = os.path.join(cache_dir, '%s-%s.bin' % (name, key))
    if not os.path.exists(out):
        write_flat(load(path), out)
    return name, out
