"""zstd decompression for format 1.2 chunks without a Python dependency: the system's libzstd
through ctypes (Debian: libzstd1, which apt itself needs), else the `zstandard` package, else
Python 3.14's compression.zstd."""

import ctypes
import ctypes.util


class ZstdError(Exception):
    """A frame that does not decompress (damage)."""


class ZstdUnavailable(Exception):
    """No zstd decompressor on this machine (not damage: the reader cannot read 1.2 chunks)."""


def _load_libzstd():
    for name in ("libzstd.so.1", ctypes.util.find_library("zstd"), "libzstd.dylib"):
        if not name:
            continue
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        lib.ZSTD_decompress.restype = ctypes.c_size_t
        lib.ZSTD_decompress.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_size_t]
        lib.ZSTD_isError.restype = ctypes.c_uint
        lib.ZSTD_isError.argtypes = [ctypes.c_size_t]
        lib.ZSTD_getErrorName.restype = ctypes.c_char_p
        lib.ZSTD_getErrorName.argtypes = [ctypes.c_size_t]
        return lib
    return None


_lib = _load_libzstd()


def decompress(data, raw_bytes):
    """The frame `data` decompressed; ZstdError if it is not one that fits `raw_bytes`."""
    if _lib is not None:
        out = ctypes.create_string_buffer(max(raw_bytes, 1))
        n = _lib.ZSTD_decompress(out, raw_bytes, data, len(data))
        if _lib.ZSTD_isError(n):
            raise ZstdError(_lib.ZSTD_getErrorName(n).decode())
        return out.raw[:n]
    try:
        import zstandard
        try:
            return zstandard.ZstdDecompressor().decompress(data, max_output_size=raw_bytes)
        except zstandard.ZstdError as e:
            raise ZstdError(str(e)) from e
    except ImportError:
        pass
    try:
        from compression import zstd
        try:
            return zstd.decompress(data)
        except zstd.ZstdError as e:
            raise ZstdError(str(e)) from e
    except ImportError:
        raise ZstdUnavailable("no zstd decompressor for format 1.2 chunks: install libzstd (Debian: libzstd1) "
                              "or `pip install zstandard`") from None
