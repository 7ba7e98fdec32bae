"""Neural-network inference in float64 fixed-order numba loops: the same bits on every CPU.

torch's CPU kernels are not: which oneDNN convolution, MKL sgemm and ATen vector kernel
(``ATEN_CPU_CAPABILITY``) runs depends on the processor, and each sums in its own order, so the
same weights and inputs give outputs that differ in the last bits from machine to machine (and
a sampling planner turns one bit into another trial; issue 19). Here every output is a sum
taken in one fixed order, in float64, by numba without fastmath: LLVM may then neither
reassociate a sum nor contract ``a * b + c`` into a fused multiply-add, so vectorising across
independent outputs (what it does for the inner loops over output channels) changes no bit, and
the exponential is built from + - * / alone instead of libm's CPU-specific variants.

Layout: feature maps are channel-last, (H, W, C) or (L, C), so the innermost loop runs over the
contiguous output channels. `conv_weights` / `linear_weights` turn torch parameters into these
layouts once, at load time (folding an eval-mode batch norm into the convolution before it).

Self-contained on purpose: numba's on-disk cache (``cache=True``) tracks a kernel's own source
file only, so a kernel calling into another module could run stale code after an edit there.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_LN2_HI = 6.93147180369123816490e-01  # ln 2 with trailing zero bits: n * _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00


@numba.njit(cache=True)
def exp(x):
    """e**x to about 1 ulp: x = n ln 2 + r, |r| <= ln 2 / 2, Taylor series of e**r to degree
    14 in Horner form, times 2**n (exact)."""
    if x != x:
        return x
    if x > 709.782712893384:
        return math.inf
    if x < -745.2:
        return 0.0
    n = math.floor(x * _INV_LN2 + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    p = 1.0
    for k in range(14, 0, -1):
        p = 1.0 + p * r / k
    return math.ldexp(p, int(n))


@numba.njit(cache=True)
def tanh(x):
    a = abs(x)
    if a > 22.0:  # tanh is 1 to double precision
        t = 1.0
    else:
        e = exp(-2.0 * a)
        t = (1.0 - e) / (1.0 + e)
    return t if x >= 0.0 else -t


@numba.njit(cache=True)
def sigmoid(x):
    return 1.0 / (1.0 + exp(-x))


@numba.njit(cache=True)
def relu_(x):
    """In place on any contiguous array; NaN stays NaN, as in torch."""
    flat = x.ravel()
    for i in range(flat.size):
        if flat[i] < 0.0:
            flat[i] = 0.0
    return x


@numba.njit(cache=True)
def conv2d(x, w, b, stride, pad_h, pad_w, relu):
    """(H, W, C) * (KH, KW, C, O) + (O,) -> (OH, OW, O), zero padding, optional ReLU.

    Each output starts at its bias and adds the products in (ky, kx, c) order, whichever of
    the two loop orders below runs: one output pixel at a time (small weights, which stay in
    cache), or one output row at a time with each weight vector reused across the row (weights
    of more than 32 k values; about twice as fast for the 256-channel layers of DRL-VO's ResNet).
    Zero inputs are skipped (they add an exact zero): the occupancy maps are mostly empty.
    """
    h, wd, _ = x.shape
    kh, kw, _, c_out = w.shape
    oh = (h + 2 * pad_h - kh) // stride + 1
    ow = (wd + 2 * pad_w - kw) // stride + 1
    out = np.empty((oh, ow, c_out))
    if w.size > 32768:
        _conv_rows(x, w, b, stride, pad_h, pad_w, out)
    else:
        _conv_pixels(x, w, b, stride, pad_h, pad_w, out)
    if relu:
        relu_(out)
    return out


@numba.njit(cache=True)
def _conv_pixels(x, w, b, stride, pad_h, pad_w, out):
    h, wd, c_in = x.shape
    kh, kw, _, c_out = w.shape
    oh, ow, _ = out.shape
    for oy in range(oh):
        for ox in range(ow):
            acc = out[oy, ox]
            for o in range(c_out):
                acc[o] = b[o]
            for ky in range(kh):
                iy = oy * stride - pad_h + ky
                if iy < 0 or iy >= h:
                    continue
                for kx in range(kw):
                    ix = ox * stride - pad_w + kx
                    if ix < 0 or ix >= wd:
                        continue
                    for c in range(c_in):
                        v = x[iy, ix, c]
                        if v == 0.0:
                            continue
                        wk = w[ky, kx, c]
                        for o in range(c_out):
                            acc[o] += v * wk[o]


@numba.njit(cache=True)
def _conv_rows(x, w, b, stride, pad_h, pad_w, out):
    h, wd, c_in = x.shape
    kh, kw, _, c_out = w.shape
    oh, ow, _ = out.shape
    for oy in range(oh):
        row = out[oy]
        for ox in range(ow):
            for o in range(c_out):
                row[ox, o] = b[o]
        for ky in range(kh):
            iy = oy * stride - pad_h + ky
            if iy < 0 or iy >= h:
                continue
            for kx in range(kw):
                for c in range(c_in):
                    wk = w[ky, kx, c]
                    for ox in range(ow):
                        ix = ox * stride - pad_w + kx
                        if ix < 0 or ix >= wd:
                            continue
                        v = x[iy, ix, c]
                        if v == 0.0:
                            continue
                        acc = row[ox]
                        for o in range(c_out):
                            acc[o] += v * wk[o]


@numba.njit(cache=True)
def linear(x, wt, b, relu):
    """(N, I) @ (I, O) + (O,) -> (N, O): bias first, then the products in input order."""
    n, n_in = x.shape
    n_out = wt.shape[1]
    out = np.empty((n, n_out))
    for r in range(n):
        acc = out[r]
        for o in range(n_out):
            acc[o] = b[o]
        for i in range(n_in):
            v = x[r, i]
            if v == 0.0:
                continue
            wi = wt[i]
            for o in range(n_out):
                acc[o] += v * wi[o]
        if relu:
            for o in range(n_out):
                if acc[o] < 0.0:
                    acc[o] = 0.0
    return out


@numba.njit(cache=True)
def adaptive_avg_pool2d(x, out_h, out_w):
    """(H, W, C) -> (out_h, out_w, C) with torch's bins [floor(i H / n), ceil((i + 1) H / n))."""
    h, w, c_in = x.shape
    out = np.zeros((out_h, out_w, c_in))
    for i in range(out_h):
        y0, y1 = (i * h) // out_h, -((-(i + 1) * h) // out_h)
        for j in range(out_w):
            x0, x1 = (j * w) // out_w, -((-(j + 1) * w) // out_w)
            acc = out[i, j]
            for y in range(y0, y1):
                for xx in range(x0, x1):
                    for c in range(c_in):
                        acc[c] += x[y, xx, c]
            count = (y1 - y0) * (x1 - x0)
            for c in range(c_in):
                acc[c] /= count
    return out


@numba.njit(cache=True)
def max_pool2d(x, kernel, stride, pad):
    """(H, W, C) -> (OH, OW, C), padding that never wins (as torch's -inf padding)."""
    h, w, c_in = x.shape
    oh = (h + 2 * pad - kernel) // stride + 1
    ow = (w + 2 * pad - kernel) // stride + 1
    out = np.full((oh, ow, c_in), -np.inf)
    for oy in range(oh):
        for ox in range(ow):
            acc = out[oy, ox]
            for ky in range(kernel):
                iy = oy * stride - pad + ky
                if iy < 0 or iy >= h:
                    continue
                for kx in range(kernel):
                    ix = ox * stride - pad + kx
                    if ix < 0 or ix >= w:
                        continue
                    for c in range(c_in):
                        v = x[iy, ix, c]
                        if v > acc[c] or v != v:
                            acc[c] = v
    return out


@numba.njit(cache=True)
def lstm_last_hidden(seq, wih_t, whh_t, b):
    """Last hidden state of a one-layer LSTM from zero state; seq (T, I), wih_t (I, 4H),
    whh_t (H, 4H), b = b_ih + b_hh (4H,); torch's gate order i, f, g, o."""
    hidden = whh_t.shape[0]
    h = np.zeros(hidden)
    c = np.zeros(hidden)
    for t in range(seq.shape[0]):
        gates = b.copy()
        for i in range(seq.shape[1]):
            v = seq[t, i]
            for o in range(4 * hidden):
                gates[o] += v * wih_t[i, o]
        for i in range(hidden):
            v = h[i]
            for o in range(4 * hidden):
                gates[o] += v * whh_t[i, o]
        for k in range(hidden):
            ig = sigmoid(gates[k])
            fg = sigmoid(gates[hidden + k])
            gg = tanh(gates[2 * hidden + k])
            og = sigmoid(gates[3 * hidden + k])
            c[k] = fg * c[k] + ig * gg
            h[k] = og * tanh(c[k])
    return h


@numba.njit(cache=True)
def draw_categorical(logits, temperature, u):
    """Index drawn from softmax(logits / temperature) by inverting its cumulative sum at the
    uniform u in [0, 1); the sum runs in index order, so the draw is the same on every CPU."""
    n = logits.size
    top = -np.inf
    for j in range(n):
        top = max(top, logits[j] / temperature)
    cum = np.empty(n)
    total = 0.0
    for j in range(n):
        total += exp(logits[j] / temperature - top)
        cum[j] = total
    target = u * total
    for j in range(n):
        if target < cum[j]:
            return j
    for j in range(n - 1, -1, -1):  # u * total rounded up to total: the last possible index
        if cum[j] > (cum[j - 1] if j > 0 else 0.0):
            return j
    return n - 1


# The conditional PixelCNN of CrowdSurfer (models/pixelcnn.py), sampled position by position.


@numba.njit(cache=True)
def pixelcnn_position(acts, s, p, net):
    """Every layer's output at position p of sample s (acts[s, 0, :p] holds its embedded
    indices), then the head's logits there. ``net``: see `pixelcnn_sample`."""
    _, position, conv_w, conv_b, cond_bias, out_w, out_b, h1w, h1b, h2w, h2b = net
    n_layers, kernel, channels, _ = conv_w.shape
    h = np.empty(2 * channels)
    g = np.empty(channels)
    for layer in range(n_layers):
        left = kernel if layer == 0 else kernel - 1  # the first layer excludes position p
        for o in range(2 * channels):
            h[o] = conv_b[layer, o]
        for k in range(kernel):
            src = p - left + k
            if src < 0:
                continue
            for c in range(channels):
                v = acts[s, layer, src, c]
                if v == 0.0:
                    continue
                for o in range(2 * channels):
                    h[o] += v * conv_w[layer, k, c, o]
        for o in range(2 * channels):
            h[o] += cond_bias[layer, o]
        for c in range(channels):
            g[c] = tanh(h[c]) * sigmoid(h[channels + c])
        y = out_b[layer].copy()
        for c in range(channels):
            v = g[c]
            for o in range(channels):
                y[o] += v * out_w[layer, c, o]
        for o in range(channels):
            if layer == 0:  # no residual into the first layer's output; position joins here
                acts[s, 1, p, o] = y[o] + position[p, o]
            else:
                acts[s, layer + 1, p, o] = acts[s, layer, p, o] + y[o]
    z = relu_(acts[s, n_layers, p].copy())[None]
    return linear(linear(z, h1w, h1b, True), h2w, h2b, False)[0]


@numba.njit(cache=True)
def pixelcnn_sample(net, uniforms, temperature, autoregressive):
    """(num, L) code indices, index [s, i] drawn at the uniform uniforms[s, i].

    ``net`` = (embed (K, C), position (L, C), conv_w (layers, kernel, C, 2C), conv_b
    (layers, 2C), cond_bias (layers, 2C): each layer's projected conditioning, out_w
    (layers, C, C), out_b (layers, C), and the head's two linear layers h1w, h1b, h2w, h2b).
    """
    embed, conv_w, h2b = net[0], net[2], net[10]
    num, length = uniforms.shape
    n_layers, _, channels, _ = conv_w.shape
    acts = np.zeros((num, n_layers + 1, length, channels))
    idx = np.zeros((num, length), np.int64)
    if not autoregressive:
        # One pass over an all-zero sequence: every sample sees the same input.
        for p in range(length):
            acts[0, 0, p] = embed[0]
        for p in range(length):
            logits = pixelcnn_position(acts, 0, p, net)
            for s in range(num):
                idx[s, p] = draw_categorical(logits, temperature, uniforms[s, p])
        return idx
    logits = np.empty((num, h2b.size))
    for p in range(length):
        for s in range(num):
            twin = -1  # an earlier sample with the same prefix has the same position p
            for q in range(s):
                same = True
                for j in range(p):
                    if idx[q, j] != idx[s, j]:
                        same = False
                        break
                if same:
                    twin = q
                    break
            if twin >= 0:
                acts[s, 1:, p] = acts[twin, 1:, p]
                logits[s] = logits[twin]
            else:
                logits[s] = pixelcnn_position(acts, s, p, net)
            idx[s, p] = draw_categorical(logits[s], temperature, uniforms[s, p])
            acts[s, 0, p] = embed[idx[s, p]]
    return idx


@numba.njit(cache=True)
def vqvae_decode(codes, fc_w, fc_b, conv0_w, conv0_b, conv1_w, conv1_b, length, pad0, pad1):
    """CrowdSurfer's VQ-VAE decoder (models/vqvae.py) for rows of flattened quantised latents
    (R, L * D): fc + ReLU to a (length, hidden) map, conv1d + ReLU, conv1d -> (R, length, 2)."""
    rows = codes.shape[0]
    out = np.empty((rows, length, conv1_w.shape[3]))
    for r in range(rows):
        x = linear(codes[r : r + 1], fc_w, fc_b, True).reshape(1, length, -1)
        x = conv2d(x, conv0_w, conv0_b, 1, 0, pad0, True)
        out[r] = conv2d(x, conv1_w, conv1_b, 1, 0, pad1, False)[0]
    return out


def as_f64(t) -> np.ndarray:
    """A torch tensor (or array) as a C-contiguous float64 array (exact: float32 -> float64)."""
    a = t.detach().cpu().numpy() if hasattr(t, "detach") else np.asarray(t)
    return np.ascontiguousarray(a, dtype=np.float64)


def fold_batchnorm(w: np.ndarray, b: np.ndarray, bn) -> tuple[np.ndarray, np.ndarray]:
    """Convolution (O, ...) weights and bias with an eval-mode BatchNorm after it folded in."""
    scale = as_f64(bn.weight) / np.sqrt(as_f64(bn.running_var) + float(bn.eps))
    w = w * scale.reshape(-1, *([1] * (w.ndim - 1)))
    return w, (b - as_f64(bn.running_mean)) * scale + as_f64(bn.bias)


def conv_weights(conv, bn=None) -> tuple[np.ndarray, np.ndarray]:
    """A torch Conv1d / Conv2d (and an optional BatchNorm after it) as (KH, KW, C, O) weights
    and (O,) bias for `conv2d` (a Conv1d becomes KH = 1)."""
    w = as_f64(conv.weight)
    b = as_f64(conv.bias) if conv.bias is not None else np.zeros(w.shape[0])
    if bn is not None:
        w, b = fold_batchnorm(w, b, bn)
    if w.ndim == 3:
        w = w[:, :, None, :]
    return np.ascontiguousarray(w.transpose(2, 3, 1, 0)), np.ascontiguousarray(b)


def linear_weights(layer, chw: tuple[int, int, int] | None = None):
    """A torch Linear as (I, O) weights and (O,) bias for `linear`. ``chw``: the input is a
    torch flatten of a (C, H, W) map that we hold channel-last; the columns are permuted to
    read it flattened as (H, W, C)."""
    w = as_f64(layer.weight)
    if chw is not None:
        c, h, wd = chw
        w = w.reshape(-1, c, h, wd).transpose(0, 2, 3, 1).reshape(w.shape[0], -1)
    b = as_f64(layer.bias) if layer.bias is not None else np.zeros(w.shape[0])
    return np.ascontiguousarray(w.T), np.ascontiguousarray(b)
