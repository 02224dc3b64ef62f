"""A Python binding of the t3dv decoder through its C interface (t3dv/t3dv.h), with ctypes.

    import t3dv
    with t3dv.Decoder("clip.t3dv") as d:
        print(d.frame_count, d.fps)
        f = d.frame(0, normals=True)     # Frame: NumPy arrays, copied out of the decoder
        f.positions                      # (V, 3) float32
        f.indices                        # (T, 3) uint32
        f.uvs                            # (V, 2) float32, or None
        d.skim_timeline(2)               # uint32 frame numbers of skim level 2's timeline

The shared library is found from the `library` argument, else the T3DV_LIBRARY environment
variable, else the system's search (ctypes.util.find_library("t3dv_decoder")). It needs the
shared build (-DBUILD_SHARED_LIBS=ON), which exports the C interface only. A Decoder is used by
one thread at a time, as the C handle it wraps. Errors raise t3dv.Error with the C status and
message (naming the frame, chunk and byte).
"""
import ctypes
import ctypes.util
import os
from collections import namedtuple

import numpy as np

__all__ = ["Decoder", "Error", "Frame", "load_library"]

NONE = 0xFFFFFFFF
DECODE_NORMALS = 1
MEMORY_COPY = 1
_POSITIONS, _NORMALS, _UVS, _INDICES = 0, 1, 2, 3
IMAGE_TYPES = {1: "png", 2: "jpeg"}

_u32, _u64, _f64, _sz = ctypes.c_uint32, ctypes.c_uint64, ctypes.c_double, ctypes.c_size_t


class _Limits(ctypes.Structure):
    _fields_ = [(n, _u32) for n in ("max_frames", "max_vertices_per_keyframe", "max_bones",
                                    "max_texture_width", "max_texture_height", "max_chunk_count",
                                    "max_record_slots", "max_submeshes")] + \
               [("max_keyframe_cache_bytes", _u64), ("max_chunk_bytes", _u64)]


class _Allocator(ctypes.Structure):
    _fields_ = [("alloc", ctypes.c_void_p), ("free", ctypes.c_void_p), ("opaque", ctypes.c_void_p)]


class _Settings(ctypes.Structure):
    _fields_ = [("struct_size", _u32), ("flags", _u32), ("limits", _Limits),
                ("keyframe_cache_bytes", _u64), ("allocator", _Allocator),
                ("log", ctypes.c_void_p), ("log_opaque", ctypes.c_void_p),
                ("log_level", ctypes.c_int), ("reserved", _u32 * 15)]


class _FileInfo(ctypes.Structure):
    _fields_ = [(n, _u32) for n in ("struct_size", "version_major", "version_minor", "profile",
                                    "frame_count", "fps_num", "fps_den", "keyframe_count",
                                    "texture_count", "has_dictionary", "has_skims", "reserved0")] + \
               [("file_bytes", _u64), ("fps", _f64), ("reserved", _u32 * 8)]


class _FrameInfo(ctypes.Structure):
    _fields_ = [(n, _u32) for n in ("struct_size", "frame", "keyframe", "vertex_count",
                                    "triangle_count", "submesh_count", "has_uvs", "has_normals",
                                    "interpolated", "residual", "subdivided")] + \
               [("reserved", _u32 * 9)]


class _Submesh(ctypes.Structure):
    _fields_ = [("first_triangle", _u32), ("triangle_count", _u32), ("texture", _u32),
                ("diffuse", ctypes.c_float * 3)]


class _Texture(ctypes.Structure):
    _fields_ = [("struct_size", _u32), ("format", _u32), ("width", _u32), ("height", _u32),
                ("data", ctypes.POINTER(ctypes.c_uint8)), ("size", _sz)]


class _DictionaryInfo(ctypes.Structure):
    _fields_ = [(n, _u32) for n in ("struct_size", "frame_count", "class_count", "label_count")] + \
               [("reserved", _u32 * 4)]


SUBMESH_DTYPE = np.dtype([("first_triangle", "<u4"), ("triangle_count", "<u4"),
                          ("texture", "<u4"), ("diffuse", "<f4", (3,))])

Frame = namedtuple("Frame", "frame keyframe positions normals uvs indices submeshes "
                            "interpolated residual subdivided")
Frame.__doc__ = "A decoded frame: NumPy arrays owned by Python (copied from the decoder)."

Texture = namedtuple("Texture", "format width height data")


class Error(Exception):
    """A failed call: `status` is the C t3dv_status, `name` its name, the text the message."""

    def __init__(self, status, name, message):
        super().__init__(message or name)
        self.status, self.name = status, name


_lib = None


def load_library(library=None):
    """Loads (once) and declares the C interface of the shared decoder library."""
    global _lib
    if _lib is not None and library is None:
        return _lib
    path = library or os.environ.get("T3DV_LIBRARY") or ctypes.util.find_library("t3dv_decoder")
    if not path:
        raise OSError("libt3dv_decoder not found: pass library= or set T3DV_LIBRARY")
    lib = ctypes.CDLL(path)
    P = ctypes.POINTER
    dec = ctypes.c_void_p
    sig = {
        "t3dv_version": (_u32, []),
        "t3dv_version_string": (ctypes.c_char_p, []),
        "t3dv_format_version": (None, [P(_u32), P(_u32)]),
        "t3dv_status_name": (ctypes.c_char_p, [ctypes.c_int]),
        "t3dv_default_settings": (None, [P(_Settings)]),
        "t3dv_decoder_create": (ctypes.c_int, [P(_Settings), P(dec)]),
        "t3dv_decoder_destroy": (None, [dec]),
        "t3dv_decoder_error": (ctypes.c_char_p, [dec]),
        "t3dv_decoder_open_file": (ctypes.c_int, [dec, ctypes.c_char_p]),
        "t3dv_decoder_open_memory": (ctypes.c_int, [dec, ctypes.c_void_p, _sz, _u32]),
        "t3dv_get_file_info": (ctypes.c_int, [dec, P(_FileInfo)]),
        "t3dv_decode_frame": (ctypes.c_int, [dec, _u32, _u32, P(_FrameInfo)]),
        "t3dv_copy_attribute": (ctypes.c_int, [dec, ctypes.c_int, ctypes.c_void_p, _sz, _sz]),
        "t3dv_copy_submeshes": (ctypes.c_int, [dec, P(_Submesh), _sz]),
        "t3dv_get_texture": (ctypes.c_int, [dec, _u32, P(_Texture)]),
        "t3dv_get_dictionary_info": (ctypes.c_int, [dec, P(_DictionaryInfo)]),
        "t3dv_get_frame_class": (ctypes.c_int, [dec, _u32, P(_u32), P(_u32)]),
        "t3dv_label_text": (ctypes.c_char_p, [dec, _u32]),
        "t3dv_get_skim_levels": (ctypes.c_int, [dec, P(P(_u32)), P(_sz)]),
        "t3dv_get_skim_timeline": (ctypes.c_int, [dec, _u32, P(P(_u32)), P(_sz), P(P(_u32)),
                                                  P(_sz)]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    _lib = lib
    return lib


def version():
    """The linked library's SDK version string and the format version it reads."""
    lib = load_library()
    major, minor = _u32(), _u32()
    lib.t3dv_format_version(ctypes.byref(major), ctypes.byref(minor))
    return lib.t3dv_version_string().decode(), (major.value, minor.value)


class Decoder:
    """An opened .t3dv: a path, or bytes (copied into the decoder)."""

    def __init__(self, source, *, library=None, cache_bytes=None):
        self._lib = load_library(library)
        settings = _Settings()
        self._lib.t3dv_default_settings(ctypes.byref(settings))
        if cache_bytes is not None:
            settings.keyframe_cache_bytes = cache_bytes
        handle = ctypes.c_void_p()
        if self._lib.t3dv_decoder_create(ctypes.byref(settings), ctypes.byref(handle)) != 0:
            raise MemoryError("t3dv_decoder_create failed")
        self._d = handle
        if isinstance(source, (bytes, bytearray, memoryview)):
            data = bytes(source)
            self._check(self._lib.t3dv_decoder_open_memory(self._d, data, len(data), MEMORY_COPY))
        else:
            self._check(self._lib.t3dv_decoder_open_file(self._d, os.fsencode(source)))
        info = _FileInfo(struct_size=ctypes.sizeof(_FileInfo))
        self._check(self._lib.t3dv_get_file_info(self._d, ctypes.byref(info)))
        self.frame_count = info.frame_count
        self.fps = info.fps
        self.keyframe_count = info.keyframe_count
        self.texture_count = info.texture_count
        self.version = (info.version_major, info.version_minor)
        self.has_dictionary = bool(info.has_dictionary)
        self.has_skims = bool(info.has_skims)

    def _check(self, status):
        if status != 0:
            name = self._lib.t3dv_status_name(status).decode()
            raise Error(status, name, self._lib.t3dv_decoder_error(self._d).decode(errors="replace"))

    def close(self):
        if getattr(self, "_d", None):
            self._lib.t3dv_decoder_destroy(self._d)
            self._d = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()

    def _copy(self, attribute, array):
        self._check(self._lib.t3dv_copy_attribute(self._d, attribute, array.ctypes.data,
                                                  array.nbytes, 0))
        return array

    def frame(self, i, normals=False):
        """Decodes frame i (of the full timeline) into a Frame of NumPy arrays."""
        info = _FrameInfo(struct_size=ctypes.sizeof(_FrameInfo))
        self._check(self._lib.t3dv_decode_frame(self._d, i, DECODE_NORMALS if normals else 0,
                                                ctypes.byref(info)))
        v, t = info.vertex_count, info.triangle_count
        positions = self._copy(_POSITIONS, np.empty((v, 3), np.float32))
        nrm = self._copy(_NORMALS, np.empty((v, 3), np.float32)) if normals else None
        uvs = self._copy(_UVS, np.empty((v, 2), np.float32)) if info.has_uvs else None
        indices = self._copy(_INDICES, np.empty((t, 3), np.uint32))
        subs = (_Submesh * max(1, info.submesh_count))()
        self._check(self._lib.t3dv_copy_submeshes(self._d, subs, info.submesh_count))
        submeshes = np.frombuffer(bytes(subs), SUBMESH_DTYPE)[:info.submesh_count].copy()
        return Frame(i, info.keyframe, positions, nrm, uvs, indices, submeshes,
                     bool(info.interpolated), bool(info.residual), bool(info.subdivided))

    def texture(self, t):
        """Texture t as stored: Texture(format 'png'|'jpeg', width, height, bytes)."""
        tex = _Texture(struct_size=ctypes.sizeof(_Texture))
        self._check(self._lib.t3dv_get_texture(self._d, t, ctypes.byref(tex)))
        return Texture(IMAGE_TYPES.get(tex.format, str(tex.format)), tex.width, tex.height,
                       ctypes.string_at(tex.data, tex.size))

    def skim_levels(self):
        levels, count = ctypes.POINTER(_u32)(), _sz()
        self._check(self._lib.t3dv_get_skim_levels(self._d, ctypes.byref(levels),
                                                   ctypes.byref(count)))
        return [levels[k] for k in range(count.value)]

    def skim_timeline(self, level):
        """Skim level `level`'s timeline: the frames it plays, as a uint32 array."""
        t, n = ctypes.POINTER(_u32)(), _sz()
        self._check(self._lib.t3dv_get_skim_timeline(self._d, level, ctypes.byref(t),
                                                     ctypes.byref(n), None, None))
        return np.ctypeslib.as_array(t, shape=(n.value,)).copy() if n.value else \
            np.empty(0, np.uint32)

    def frame_classes(self):
        """Per frame its class (uint32 array) and its label (str, or None when unlabelled)."""
        info = _DictionaryInfo(struct_size=ctypes.sizeof(_DictionaryInfo))
        self._check(self._lib.t3dv_get_dictionary_info(self._d, ctypes.byref(info)))
        classes = np.empty(info.frame_count, np.uint32)
        labels = []
        c, label = _u32(), _u32()
        for f in range(info.frame_count):
            self._check(self._lib.t3dv_get_frame_class(self._d, f, ctypes.byref(c),
                                                       ctypes.byref(label)))
            classes[f] = c.value
            text = self._lib.t3dv_label_text(self._d, label.value) if label.value != NONE else None
            labels.append(text.decode() if text is not None else None)
        return classes, labels


def canonical_bytes(frame):
    """The SHA-256 input of spec/reconstruction.md §5 for a Frame."""
    header = np.array([len(frame.positions), len(frame.indices), frame.uvs is not None, 0], "<u4")
    parts = [header.tobytes(), frame.positions.astype("<f4").tobytes()]
    if frame.uvs is not None:
        parts.append(frame.uvs.astype("<f4").tobytes())
    parts.append(frame.indices.astype("<u4").tobytes())
    return b"".join(parts)
