"""Reading and writing image files at their own bit depth.

PNG is read and written here (zlib from the standard library, the row filters natively) because
Pillow decodes 16-bit colour PNGs to 8 bits (a 16-bit normal or height map must stay 16-bit from the
file to the bake) and Blender 4.2's Python has no Pillow. JPEG, TIFF, BMP, TGA and the PNG variants
this reader does not take (palettes, interlacing, fewer than 8 bits) go through Pillow; OpenEXR goes
through OpenImageIO or the OpenEXR module when one is installed (Blender reads EXR itself and passes
arrays)."""
from __future__ import annotations

import os
import struct
import zlib

import numpy as np

from . import _core

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # colour type -> channels (grey, RGB, grey + alpha, RGBA)


class ImageFile:
    """pixels: H x W x C float32, values in [0, 1] for integer files (divided by 2^bits - 1), as
    stored for float files; bit_depth: 8, 16 or 32 (float); path: where it came from."""

    def __init__(self, pixels, bit_depth, path=None):
        self.pixels = pixels
        self.bit_depth = bit_depth
        self.path = path

    @property
    def size(self):
        return self.pixels.shape[1], self.pixels.shape[0]


def _png_chunks(data, path):
    if not data.startswith(PNG_SIGNATURE):
        raise ValueError(f"{path}: not a PNG file")
    at = len(PNG_SIGNATURE)
    while at + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if len(body) != length:
            raise ValueError(f"{path}: the PNG ends inside its {kind.decode('latin-1')} chunk (a truncated file?)")
        yield kind, body
        at += 12 + length


def _read_png(path, data):
    """The PNG at its own depth, or None for the variants left to Pillow (8-bit with a palette or
    interlacing, fewer than 8 bits)."""
    header, idat = None, []
    for kind, body in _png_chunks(data, path):
        if kind == b"IHDR":
            if len(body) < 13:
                raise ValueError(f"{path}: the PNG header chunk is too short (a corrupt file?)")
            header = struct.unpack(">IIBBBBB", body[:13])
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError(f"{path}: the PNG has no header chunk")
    width, height, bits, colour_type, _, _, interlace = header
    if bits == 8 and (colour_type not in PNG_CHANNELS or interlace) or bits < 8:
        return None
    if bits != 16 and bits != 8:
        raise ValueError(f"{path}: the PNG has {bits} bits per sample (a corrupt file?)")
    if colour_type not in PNG_CHANNELS or interlace:
        raise ValueError(f"{path}: 16-bit PNG with colour type {colour_type}{' and interlacing' if interlace else ''} "
                         f"is not supported; save it non-interlaced as grey, RGB or RGBA")
    channels = PNG_CHANNELS[colour_type]
    try:
        filtered = zlib.decompress(b"".join(idat))
    except zlib.error as exc:
        raise ValueError(f"{path}: the PNG's image data is corrupt ({exc})") from None
    sample_bytes = bits // 8
    row_bytes = width * channels * sample_bytes
    try:
        raw = _core.unfilter_png_scanlines(filtered, height, row_bytes, channels * sample_bytes)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    values = np.frombuffer(raw, dtype=">u2" if bits == 16 else np.uint8).reshape(height, width, channels)
    return ImageFile(values.astype(np.float32) / float((1 << bits) - 1), bits, path)


def _read_exr(path):
    try:
        import OpenImageIO as oiio
    except ImportError:
        oiio = None
    if oiio is not None:
        source = oiio.ImageInput.open(path)
        if source is None:
            raise ValueError(f"{path}: cannot read the EXR ({oiio.geterror()})")
        try:
            pixels = source.read_image(oiio.FLOAT)
        finally:
            source.close()
        if pixels is None:
            raise ValueError(f"{path}: cannot read the EXR's pixels")
        return ImageFile(np.ascontiguousarray(pixels, dtype=np.float32).reshape(pixels.shape[0], pixels.shape[1], -1),
                         32, path)
    try:
        import OpenEXR
    except ImportError:
        raise ValueError(f"{path}: reading OpenEXR needs OpenImageIO (apt install python3-openimageio) or the "
                         f"OpenEXR module (pip install OpenEXR); or pass the map as a float array") from None
    with OpenEXR.File(path) as exr:
        channels = exr.channels()
        for name in ("RGBA", "RGB", "Y", "R"):
            if name in channels:
                pixels = np.asarray(channels[name].pixels, dtype=np.float32)
                break
        else:
            raise ValueError(f"{path}: the EXR has no RGB, RGBA or Y channels (it has {', '.join(channels)})")
    return ImageFile(pixels.reshape(pixels.shape[0], pixels.shape[1], -1), 32, path)


def _read_with_pillow(path):
    try:
        from PIL import Image
    except ImportError as exc:  # pragma: no cover - PIL ships with the supported runtimes
        raise ValueError(f"{path}: reading this format needs Pillow; pass a numpy array instead") from exc
    try:
        with Image.open(path) as im:
            im.load()
            if im.mode in ("I;16", "I;16B", "I;16L"):
                return ImageFile(np.asarray(im, dtype=np.float32)[:, :, None] / 65535.0, 16, path)
            if im.mode == "I":  # 16-bit grey often opens as 32-bit integers
                values = np.asarray(im, dtype=np.float64)
                return ImageFile((values / 65535.0).astype(np.float32)[:, :, None], 16, path)
            if im.mode == "F":
                return ImageFile(np.asarray(im, dtype=np.float32)[:, :, None], 32, path)
            if im.mode not in ("L", "LA", "RGB", "RGBA"):
                im = im.convert("RGBA" if "A" in im.getbands() or "transparency" in im.info else "RGB")
            values = np.asarray(im)
            if values.ndim == 2:
                values = values[:, :, None]
            return ImageFile(values.astype(np.float32) / 255.0, 8, path)
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the image ({exc})") from None


def read_image(path):
    """Reads an image file at its own bit depth: an ImageFile. Raises ValueError naming the file when
    it is missing, unreadable or of an unsupported kind."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise ValueError(f"cannot read {path!r}: no such file")
    if path.lower().endswith(".exr"):
        return _read_exr(path)
    with open(path, "rb") as f:
        head = f.read(len(PNG_SIGNATURE))
        if head == PNG_SIGNATURE:
            image = _read_png(path, head + f.read())
            if image is not None:
                return image
    return _read_with_pillow(path)


def image_size(path):
    """(width, height) of an image file from its header, without decoding the pixels (PNG and JPEG
    here, other formats through Pillow). Raises ValueError naming the file when it cannot tell."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            head = f.read(24)
            if head.startswith(PNG_SIGNATURE) and head[12:16] == b"IHDR":
                return struct.unpack(">II", head[16:24])
            if head.startswith(b"\xff\xd8"):  # JPEG: segment by segment to the first start of frame
                f.seek(2)
                while True:
                    segment = f.read(4)
                    if len(segment) < 4 or segment[0] != 0xFF:
                        break
                    marker, length = segment[1], struct.unpack(">H", segment[2:4])[0]
                    if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
                        frame = f.read(5)
                        if len(frame) == 5:
                            height, width = struct.unpack(">HH", frame[1:5])
                            return width, height
                        break
                    f.seek(length - 2, os.SEEK_CUR)
    except OSError as exc:
        raise ValueError(f"cannot read {path!r}: {exc.strerror or exc}") from None
    try:
        from PIL import Image

        with Image.open(path) as im:
            return im.size
    except (ImportError, OSError):
        raise ValueError(f"cannot read the size of {path!r}") from None


def _png_chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def write_png(path, pixels, bits=8):
    """Writes H x W x C (C = 1..4) values in [0, 1] (clipped) as an 8- or 16-bit PNG, row 0 at the top.
    Values are rounded to the nearest level; no other step."""
    if bits not in (8, 16):
        raise ValueError(f"bits must be 8 or 16, got {bits!r}")
    a = np.asarray(pixels, dtype=np.float64)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or not 1 <= a.shape[2] <= 4 or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"pixels must be an H x W x C array with C in 1..4, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("pixels contain NaN or infinite values")
    height, width, channels = a.shape
    top = (1 << bits) - 1
    levels = np.rint(np.clip(a, 0.0, 1.0) * top)
    stored = np.ascontiguousarray(levels.astype(">u2" if bits == 16 else np.uint8))
    rows = np.concatenate([np.zeros((height, 1), dtype=np.uint8), stored.reshape(height, -1).view(np.uint8)], axis=1)
    colour_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    data = (PNG_SIGNATURE + _png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bits, colour_type, 0, 0, 0))
            + _png_chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + _png_chunk(b"IEND", b""))
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)
