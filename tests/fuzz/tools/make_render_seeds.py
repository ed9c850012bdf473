#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the render target's hand-made seeds that reach accepted renders (corpus/render/accepted-*):
a small CT, a raw view and a gantry view, and renders of both with both methods. The layout is
the one fuzz_render.cpp reads, front to back. Usage: tests/fuzz/tools/make_render_seeds.py"""
import os
import struct

SIDDON, TRILINEAR = 1, 2
I16_HU, F32_MU = 1, 2


def u8(x): return struct.pack('<B', x)
def i8(x): return struct.pack('<b', x)
def u16(x): return struct.pack('<H', x)
def i32(x): return struct.pack('<i', x)
def f64(*xs): return b''.join(struct.pack('<d', x) for x in xs)


def config(threads, views, cols, rows, features, step=None):
    shape = (threads - 1) | ((views - 1) << 1) | (0x80 if step is not None else 0)
    out = u8(shape) + u8(cols - 1) + u8(rows - 1) + u8(features)
    return out + (f64(step) if step is not None else b'')


def volume(dims, spacing, origin, voxel_type, mu_water, air_hu, values, iso):
    out = b''.join(u8(d - 1) for d in dims) + f64(*spacing) + f64(*origin) + u8(voxel_type)
    out += f64(mu_water, air_hu)
    count = dims[0] * dims[1] * dims[2]
    assert len(values) == count
    if voxel_type == I16_HU:  # int16 voxels packed at the front of the 4 bytes per voxel
        data = b''.join(struct.pack('<h', v) for v in values)
        data += bytes(4 * count - len(data))
    else:
        data = b''.join(struct.pack('<f', v) for v in values)
    return out + data + f64(*iso)


def raw_view(source, centre, u, v, pixel, cols, rows, index):
    return u8(0) + f64(*source, *centre, *u, *v, *pixel) + i8(cols) + i8(rows) + i8(index)


def gantry_view(sad, sid, gantry_deg, pitch, cols, rows, index):
    return u8(1) + f64(sad, sid, gantry_deg, pitch) + i8(cols) + i8(rows) + i8(index)


def render(pose, view, method, image_len):
    return f64(*pose) + i8(view) + u8(method) + u16(image_len)


def seeds():
    dims = (4, 4, 4)
    hu = [(i * 397) % 1800 - 900 for i in range(64)]          # -900..899 HU
    mu = [0.002 * ((i * 13) % 17) for i in range(64)]          # 0..0.032 per mm
    raw = raw_view((0, 0, 1000), (0, 0, -500), (1, 0, 0), (0, -1, 0), (8, 8), 8, 6, 0)
    gantry = gantry_view(1000, 1500, 30, 6, 7, 5, 1)
    both = config(1, 2, 8, 6, SIDDON | TRILINEAR)
    ct_i16 = volume(dims, (10, 10, 10), (-15, -15, -15), I16_HU, 0.02, -950, hu, (0, 0, 0))
    ct_f32 = volume(dims, (9, 11, 10), (-12, -17, -15), F32_MU, 0.02, -950, mu, (1, -2, 0.5))
    still = (0, 0, 0, 0, 0, 0)
    moved = (2.5, -1.5, 4, 3, -2, 1)
    # One thread, I16: Siddon on the raw view into more than its pixels (the rest must stay
    # untouched), trilinear on the gantry view into exactly its pixels, Siddon on the gantry view.
    yield 'accepted-i16-siddon-raw-trilinear-gantry', both + ct_i16 + raw + gantry + \
        render(still, 0, SIDDON, 8 * 6 + 9) + render(moved, 1, TRILINEAR, 7 * 5) + render(moved, 1, SIDDON, 7 * 5 + 1)
    # Two threads, F32, a trilinear step of its own: trilinear on the raw view, Siddon on both.
    yield 'accepted-f32-trilinear-raw-siddon-gantry', config(2, 2, 8, 6, SIDDON | TRILINEAR, 2.5) + ct_f32 + \
        raw + gantry + render(moved, 0, TRILINEAR, 8 * 6) + render(still, 1, SIDDON, 299) + \
        render(moved, 0, SIDDON, 8 * 6 + 1)
    # One view slot, the gantry view set over the raw one at index 0 (views[0] is the gantry's
    # 7 x 5 after it, so pixels 35.. of a 48-float image must stay untouched); trilinear only.
    yield 'accepted-trilinear-gantry-over-raw', config(1, 1, 8, 6, TRILINEAR) + ct_i16 + raw + \
        gantry_view(800, 1200, -60, 7, 7, 5, 0) + render(moved, 0, TRILINEAR, 8 * 6) + \
        render(still, 0, SIDDON, 8 * 6) + render(still, 0, TRILINEAR, 7 * 5 - 1)


if __name__ == '__main__':
    folder = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'corpus', 'render')
    for name, data in seeds():
        with open(os.path.join(folder, name), 'wb') as f:
            f.write(data)
        print(name, len(data), 'bytes')
