// JavaScript side of web/src/t3dv_web.cpp's codec hooks (an emscripten --js-library).
// Module.t3dvDraco (the draco3d decoder module) and Module.t3dvZstd (zstddec's decode: the
// zstd library's decoder in WebAssembly) are set by web/t3dv.js. On failure each leaves a message in Module.t3dvLastError.
mergeInto(LibraryManager.library, {
  t3dvw_js_draco_decode: function (ptr, size, out) {
    const draco = Module["t3dvDraco"];
    const H32 = (p, v) => { HEAPU32[(p >> 2)] = v; };
    if (!draco) {
      Module["t3dvLastError"] = "no Draco decoder installed";
      H32(out + 12, 1);
      return -1;
    }
    const decoder = new draco.Decoder();
    const mesh = new draco.Mesh();
    try {
      const bytes = HEAP8.slice(ptr, ptr + size);
      const status = decoder.DecodeArrayToMesh(bytes, size, mesh);
      if (!status.ok() || mesh.ptr === 0) {
        Module["t3dvLastError"] = "Draco decode failed: " + status.error_msg();
        draco.destroy(status);
        H32(out + 12, 1);
        return -1;
      }
      draco.destroy(status);
      let pos = null, uv = null, mat = null, bad = -1;
      const n = mesh.num_attributes();
      for (let i = 0; i < n; ++i) {
        const a = decoder.GetAttribute(mesh, i);
        const t = a.attribute_type();
        const c = a.num_components();
        if (t === draco.POSITION && !pos && c === 3) pos = a;
        else if (t === draco.TEX_COORD && !uv && c === 2) uv = a;
        else if (t === draco.GENERIC && !mat && c === 1 && a.data_type() === draco.DT_UINT16) mat = a;
        else { bad = i; break; }
      }
      if (bad >= 0) {
        Module["t3dvLastError"] = "unexpected Draco attribute " + bad;
        H32(out + 12, 2);
        return -1;
      }
      if (!pos || !mat) {
        H32(out + 12, 3);
        return -1;
      }
      const np = mesh.num_points();
      const nf = mesh.num_faces();
      const res = {};
      const grab = (attr, comps, type, Arr) => {
        const bytes = np * comps * Arr.BYTES_PER_ELEMENT;
        const p = draco._malloc(bytes);
        const ok = decoder.GetAttributeDataArrayForAllPoints(mesh, attr, type, bytes, p);
        const heap = type === draco.DT_FLOAT32 ? draco.HEAPF32 : draco.HEAPU16;
        const arr = ok ? new Arr(heap.buffer, p, np * comps).slice() : null;
        draco._free(p);
        return arr;
      };
      res.positions = grab(pos, 3, draco.DT_FLOAT32, Float32Array);
      if (!res.positions) {
        Module["t3dvLastError"] = "unreadable positions";
        H32(out + 12, 1);
        return -1;
      }
      if (uv) {
        res.uvs = grab(uv, 2, draco.DT_FLOAT32, Float32Array);
        if (!res.uvs) {
          Module["t3dvLastError"] = "unreadable uvs";
          H32(out + 12, 1);
          return -1;
        }
      }
      res.materials = grab(mat, 1, draco.DT_UINT16, Uint16Array);
      {
        const bytes = nf * 12;
        const p = draco._malloc(bytes);
        decoder.GetTrianglesUInt32Array(mesh, bytes, p);
        res.faces = new Uint32Array(draco.HEAPU32.buffer, p, nf * 3).slice();
        draco._free(p);
      }
      Module["t3dvDracoOut"] = res;
      H32(out, np);
      H32(out + 4, nf);
      H32(out + 8, uv ? 1 : 0);
      H32(out + 12, 0);
      return np;
    } catch (e) {
      Module["t3dvLastError"] = "Draco decoder threw: " + e;
      H32(out + 12, 1);
      return -1;
    } finally {
      draco.destroy(mesh);
      draco.destroy(decoder);
    }
  },
  t3dvw_js_draco_take: function (positions, uvs, materials, faces) {
    const r = Module["t3dvDracoOut"];
    HEAPF32.set(r.positions, positions >> 2);
    if (r.uvs) HEAPF32.set(r.uvs, uvs >> 2);
    HEAPU16.set(r.materials, materials >> 1);
    HEAPU32.set(r.faces, faces >> 2);
    Module["t3dvDracoOut"] = null;

  },
  t3dvw_js_zstd_decompress: function (src, size, dst, cap) {
    const zstd = Module["t3dvZstd"];
    if (!zstd) {
      Module["t3dvLastError"] = "no zstd decoder installed";
      return -1;
    }
    try {
      // zstddec copies the input into its own heap (a view suffices) and returns at most `cap`
      // bytes: ZSTD_decompress with that capacity. It reports no error codes: a frame libzstd
      // rejects comes back empty, which the C++ side rejects against the frame's declared size.
      const out = zstd(HEAPU8.subarray(src, src + size), cap);
      if (out.length > cap) return -2;
      HEAPU8.set(out, dst);
      return out.length;
    } catch (e) {
      Module["t3dvLastError"] = String(e && e.message ? e.message : e);
      return -1;
    }
  },
  t3dvw_js_last_error_length: function () {
    const m = Module["t3dvLastError"] || "";
    return lengthBytesUTF8(m);
  },
  t3dvw_js_last_error_copy: function (dst, cap) {
    stringToUTF8(Module["t3dvLastError"] || "", dst, cap);
  },
});
