"""numpy's random streams, drawn inside the compiled kernel: PCG64 and its ziggurat, inlined.

A block's streams are numpy ``Generator(PCG64)`` objects (``fleet.engine.streams``). The
kernel draws from them through copies of their 128-bit states
(:class:`KernelStreams`, one ``uint64[4]`` per stream: state high, low,
increment high, low), advanced by :func:`normal` and :func:`uniform`, which
are numpy's own algorithms (PCG64 with the XSL-RR output; the 256-level
ziggurat of ``Generator.standard_normal``; ``Generator.random``'s 53-bit
double), so the numbers are the Generator's, bit for bit (a test draws both).
:func:`take` copies the states in before a kernel call and :func:`give`
writes them back after, so the Generators continue where the kernel stopped.
The kernel takes them as rows: one row that a block's trials draw from in
turn (fleet run), or one row per trial (:func:`stack`: the environments,
whose episodes each have streams of their own, so an episode does not
depend on the others in its batch).

Why: drawing through numba's ``Generator`` support calls numpy's C generator
through a function pointer for every number, which the compiler cannot see
through; inlined, the draw is plain arithmetic (measured: 8 % faster on the
bare kinematic loop, more on the full step).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numba.np.random._constants import (
    fi_double,
    ki_double,
    wi_double,
    ziggurat_nor_inv_r,
    ziggurat_nor_r,
)

from fleet.engine.jit import compiled

#: PCG64's 128-bit LCG multiplier (O'Neill's PCG_DEFAULT_MULTIPLIER_128, numpy's pcg64.h)
MULTIPLIER = (2549297995355413924 << 64) | 4865540595714422341
_MASK64 = (1 << 64) - 1


@intrinsic
def _pcg64_next(typingctx, st):
    """Advance st (uint64[4]: state hi, lo, increment hi, lo) and return the XSL-RR output (uint64)."""
    sig = types.uint64(st)

    def codegen(context, builder, signature, args):
        data = context.make_array(signature.args[0])(context, builder, args[0]).data
        i64, i128 = ir.IntType(64), ir.IntType(128)
        at = [builder.gep(data, [ir.Constant(i64, k)]) for k in range(4)]

        def wide(hi, lo):
            return builder.or_(builder.shl(builder.zext(hi, i128), ir.Constant(i128, 64)), builder.zext(lo, i128))

        state = wide(builder.load(at[0]), builder.load(at[1]))
        inc = wide(builder.load(at[2]), builder.load(at[3]))
        state = builder.add(builder.mul(state, ir.Constant(i128, MULTIPLIER)), inc)
        hi = builder.trunc(builder.lshr(state, ir.Constant(i128, 64)), i64)
        lo = builder.trunc(state, i64)
        builder.store(hi, at[0])
        builder.store(lo, at[1])
        value = builder.xor(hi, lo)
        rot = builder.lshr(hi, ir.Constant(i64, 58))
        back = builder.and_(builder.sub(ir.Constant(i64, 0), rot), ir.Constant(i64, 63))
        return builder.or_(builder.lshr(value, rot), builder.shl(value, back))

    return sig, codegen


@compiled
def uniform(st):
    """numpy's ``Generator.random()``: the top 53 bits of the next output, in [0, 1)."""
    return (_pcg64_next(st) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@compiled
def _layer(st):
    """One ziggurat trial: (the candidate x, its layer, its magnitude bits, accepted at once)."""
    r = _pcg64_next(st)
    idx = r & np.uint64(0xFF)
    r >>= np.uint64(8)
    rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
    x = rabs * wi_double[idx]
    if r & np.uint64(1):
        x = -x
    return x, idx, rabs, rabs < ki_double[idx]


@compiled
def _rejected(st, x, idx, rabs):
    """The ziggurat past its fast test (about 1 draw in 80): the edge of a layer, the tail, or a retry."""
    while True:
        if idx == 0:  # the tail beyond the last layer (Marsaglia's method, as numpy)
            while True:
                xx = -ziggurat_nor_inv_r * math.log1p(-uniform(st))
                yy = -math.log1p(-uniform(st))
                if yy + yy > xx * xx:
                    break
            if (rabs >> np.uint64(8)) & np.uint64(1):
                return -(ziggurat_nor_r + xx)
            return ziggurat_nor_r + xx
        if (fi_double[idx - 1] - fi_double[idx]) * uniform(st) + fi_double[idx] < math.exp(-0.5 * x * x):
            return x
        x, idx, rabs, fast = _layer(st)
        if fast:
            return x


@compiled
def normal(st):
    """numpy's ``Generator.standard_normal()``: the 256-level ziggurat on the next outputs.

    The fast test, which settles nearly every draw, is inlined where the kernel
    draws; the rest is one call (numba compiles an inlined loop slowly).
    """
    x, idx, rabs, fast = _layer(st)
    if not fast:
        x = _rejected(st, x, idx, rabs)
    return x


class KernelStreams(NamedTuple):
    """The states of the streams the kernel draws from (each uint64[4]; the kernel takes them as rows (r, 4):
    one row shared by a block's trials in order, or one row per trial, :func:`trial_streams`)."""

    process: np.ndarray
    measurement: np.ndarray
    ship: np.ndarray
    channel: np.ndarray
    current: np.ndarray
    navigation: np.ndarray


def _state_of(g: np.random.Generator) -> np.ndarray:
    s = g.bit_generator.state
    if s["bit_generator"] != "PCG64":
        raise TypeError(f"the kernel draws from PCG64 streams, not {s['bit_generator']}")
    st, inc = s["state"]["state"], s["state"]["inc"]
    return np.array([st >> 64, st & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)


@compiled
def trial_streams(streams, i):
    """The states trial ``i`` draws from: row ``i`` of per-trial states (n, 4), or the block's one row (1, 4)."""
    r = i if streams.process.shape[0] > 1 else 0
    return KernelStreams(streams.process[r], streams.measurement[r], streams.ship[r], streams.channel[r],
                         streams.current[r], streams.navigation[r])  # fmt: skip


def as_rows(kernel_streams: KernelStreams) -> KernelStreams:
    """Views (rows, 4) of states (4,) or (rows, 4): the kernel's argument (a block's streams are one row)."""
    return KernelStreams(*(np.ascontiguousarray(a).reshape(-1, 4) for a in kernel_streams))


def stack(per_trial: list[KernelStreams]) -> KernelStreams:
    """Per-trial states (n, 4) from n trials' own states (4,): trial i of a kernel call draws from row i."""
    return KernelStreams(*(np.stack([ks[f] for ks in per_trial]) for f in range(len(KernelStreams._fields))))


def take(streams) -> KernelStreams:
    """Copies of the kernel's streams' states (``streams``: a :class:`fleet.engine.Streams`)."""
    return KernelStreams(*(_state_of(getattr(streams, name)) for name in KernelStreams._fields))


def give(streams, kernel_streams: KernelStreams) -> None:
    """Write the kernel's states back into the Generators, which then continue from there."""
    for name, st in zip(KernelStreams._fields, kernel_streams, strict=True):
        g = getattr(streams, name)
        s = g.bit_generator.state
        s["state"] = {"state": (int(st[0]) << 64) | int(st[1]), "inc": (int(st[2]) << 64) | int(st[3])}
        g.bit_generator.state = s
