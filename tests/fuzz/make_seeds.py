#!/usr/bin/env python3
"""Writes the hand-made seeds of tests/fuzz/corpus/ (small files of every
layout each reader detects), plus heads of the shared files cut down:
    python3 tests/fuzz/make_seeds.py [SHARED_DIR]
The CGNS seeds come from make_cgns_seeds.cpp; inputs that once crashed are
added by hand as crash-<what>.bin and never regenerated."""
import base64, json, os, struct, sys, zlib

here = os.path.dirname(os.path.abspath(__file__))
corpus = os.path.join(here, 'corpus')
shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, '..', '..', '..', 'shared')

def put(target, name, data):
    d = os.path.join(corpus, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), 'wb') as f:
        f.write(data if isinstance(data, bytes) else data.encode())

def rec(payload, e='<', marker=4):
    m = struct.pack(e + ('i' if marker == 4 else 'q'), len(payload))
    return m + payload + m

def grid_values(dims):
    ni, nj, nk = dims
    xs, ys, zs = [], [], []
    for k in range(nk):
        for j in range(nj):
            for i in range(ni):
                xs.append(i + 0.1 * j); ys.append(j); zs.append(k + 0.05 * i)
    return xs, ys, zs

def grid_file(blocks, e='<', real='f', fortran=True, multi=True, iblank=False):
    out = b''
    if multi:
        h = struct.pack(e + 'i', len(blocks))
        out += rec(h, e) if fortran else h
    dims = b''.join(struct.pack(e + '3i', *d) for d in blocks)
    out += rec(dims, e) if fortran else dims
    for d in blocks:
        xs, ys, zs = grid_values(d)
        body = struct.pack(e + '%d%s' % (3 * len(xs), real), *(xs + ys + zs))
        if iblank:
            body += struct.pack(e + '%di' % len(xs), *[1 if n % 5 else 0 for n in range(len(xs))])
        out += rec(body, e) if fortran else body
    return out

def q_file(blocks, e='<', real='f', fortran=True, multi=True):
    out = b''
    if multi:
        h = struct.pack(e + 'i', len(blocks))
        out += rec(h, e) if fortran else h
    dims = b''.join(struct.pack(e + '3i', *d) for d in blocks)
    out += rec(dims, e) if fortran else dims
    for d in blocks:
        n = d[0] * d[1] * d[2]
        hdr = struct.pack(e + '4' + real, 0.5, 1.0, 1e6, 0.0)
        vals = [1.0 + 0.01 * m for m in range(n)] + [0.2] * n + [0.1] * n + [0.0] * n + [2.5] * n
        body = struct.pack(e + '%d%s' % (5 * n, real), *vals)
        out += (rec(hdr, e) + rec(body, e)) if fortran else hdr + body
    return out

def function_file(blocks, nvar=2, e='<', real='f'):
    out = rec(struct.pack(e + 'i', len(blocks)), e)
    out += rec(b''.join(struct.pack(e + '4i', *d, nvar) for d in blocks), e)
    for d in blocks:
        n = d[0] * d[1] * d[2]
        out += rec(struct.pack(e + '%d%s' % (nvar * n, real), *[0.5 * m for m in range(nvar * n)]), e)
    return out

def ascii_grid(blocks):
    lines = [str(len(blocks))] + [' '.join(map(str, d)) for d in blocks]
    for d in blocks:
        xs, ys, zs = grid_values(d)
        lines.append(' '.join('%g' % v for v in xs + ys + zs))
    return '\n'.join(lines) + '\n'

def pair(a, b):
    return struct.pack('<I', len(a)) + a + b

one = [(3, 2, 2)]
two = [(2, 2, 2), (3, 2, 2)]
# Grids: every layout the detector knows, and a 2D grid (refused).
put('plot3d_grid', 'raw_le_single_f32.xyz', grid_file(one, fortran=False, multi=False))
put('plot3d_grid', 'fortran_be_single_iblank.xyz', grid_file(one, e='>', multi=False, iblank=True))
put('plot3d_grid', 'fortran_le_multi_f64.xyz', grid_file(two, real='d'))
put('plot3d_grid', 'fortran_be_multi_iblank_f64.xyz', grid_file(two, e='>', real='d', iblank=True))
put('plot3d_grid', 'raw_be_multi.xyz', grid_file(two, e='>', fortran=False))
put('plot3d_grid', 'fortran8_le_multi.xyz', b''.join([rec(struct.pack('<i', 1), marker=8),
    rec(struct.pack('<3i', 2, 2, 2), marker=8), rec(struct.pack('<24f', *sum(grid_values((2, 2, 2)), [])), marker=8)]))
put('plot3d_grid', 'ascii_multi.xyz', ascii_grid(two))
def subrecords(data, sub, e='<'):
    """gfortran subrecords: records of a 4-byte-marker file split at `sub` bytes."""
    out, pos = b'', 0
    while pos + 8 <= len(data):
        n = struct.unpack(e + 'i', data[pos:pos + 4])[0]
        rec_bytes, at = data[pos + 4:pos + 4 + n], 0
        while True:
            part = rec_bytes[at:at + sub]
            first, last = at == 0, at + len(part) == len(rec_bytes)
            out += struct.pack(e + 'i', len(part) if last else -len(part)) + part + struct.pack(e + 'i', len(part) if first else -len(part))
            at += len(part)
            if at >= len(rec_bytes):
                break
        pos += n + 8
    return out
put('plot3d_grid', 'subrecords_le_multi.xyz', subrecords(grid_file(two), 16))
put('plot3d_grid', 'ascii_repeat_dexp.xyz', '1\n2 2 2\n4*0.0 4*1.0D0 0 0 1.D0 1.d0 0 0 1 1 4*0.0 4*1.0E+00\n')
put('plot3d_grid', 'grid_2d.xyz', rec(struct.pack('<i', 1)) + rec(struct.pack('<2i', 2, 2)) + rec(struct.pack('<8f', 0, 1, 0, 1, 0, 0, 1, 1)))
# Grid + Q, grid + function file.
put('plot3d_q', 'fortran_le_multi.bin', pair(grid_file(two), q_file(two)))
put('plot3d_q', 'fortran_be_single_f64.bin', pair(grid_file(one, e='>', real='d', multi=False), q_file(one, e='>', real='d', multi=False)))
put('plot3d_q', 'raw_le_single.bin', pair(grid_file(one, fortran=False, multi=False), q_file(one, fortran=False, multi=False)))
put('plot3d_function', 'fortran_le_multi_2var.bin', pair(grid_file(two), function_file(two)))
put('plot3d_function', 'fortran_le_single_1var.bin', pair(grid_file(one), function_file(one, nvar=1)))
# Heads of the shared files, cut down.
for name, n in [('multi-bin.xyz', 3000), ('multi-bin-C.xyz', 3000), ('multi-ascii.xyz', 3000), ('bluntfinxyz.bin', 4000), ('postxyz.bin', 4000)]:
    p = os.path.join(shared, 'data', 'plot3d', name)
    if os.path.exists(p):
        put('plot3d_grid', 'head_' + name, open(p, 'rb').read()[:n])

# Scenes: scene text, then NUL-separated overrides.
scene = {"data": {"grid": "builtin:demo", "scalar": "velocity_magnitude"},
         "transfer_function": {"range": "auto", "color": {"preset": "Viridis"}, "opacity": [[0, 0], [1, 0.3]]},
         "camera": {"projection": "perspective", "position": [9, -14, 16], "focal_point": [2, 0, 0], "view_up": [0, 0, 1]},
         "image": {"width": 64, "height": 48, "samples_per_pixel": 4}, "render": {"optical_model": "exact"}}
put('scene', 'demo_like.json', json.dumps(scene))
put('scene', 'overrides.bin', json.dumps({"data": {"grid": "g.xyz", "solution": "q.bin"}}) + '\0camera.parallel_scale=3\0image.width=32\0transfer_function.color={"preset":"Jet"}')
put('scene', 'walls_geometry_list.json', json.dumps({"data": [{"grid": "a.xyz"}, {"grid": "b.vtu", "format": "vtu"}],
    "walls": [{"block": 0, "surface": "kmin", "i": [0, 3], "color": [1, 0, 0]}],
    "geometry": [{"file": "c.obj", "scale": [1, 2, 1], "rotate": [0, 90, 0]}],
    "transfer_function": {"range": [0, 2], "unit_distance": 0.5, "color": [[0, 0, 0, 1], [1, 1, 0, 0]], "opacity": [[0, 0], [1, 1]]}}))
put('scene', 'bad_override.bin', '{"data":{"grid":"builtin:demo"}}\0image=3\0camera.position.0=1')
ex = os.path.join(here, '..', '..', 'examples')
if os.path.isdir(ex):
    for f in sorted(os.listdir(ex)):
        if f.endswith('.json'):
            put('scene', 'example_' + f, open(os.path.join(ex, f), 'rb').read())

# VTK legacy: one hexahedron with point scalars, ASCII and binary.
pts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
def vtk_legacy(binary):
    head = '# vtk DataFile Version 3.0\nseed\n%s\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n' % ('BINARY' if binary else 'ASCII')
    if binary:
        body = head.encode() + struct.pack('>24f', *sum(map(list, pts), [])) + b'\nCELLS 1 9\n' + struct.pack('>9i', 8, *range(8)) + \
            b'\nCELL_TYPES 1\n' + struct.pack('>i', 12) + b'\nPOINT_DATA 8\nSCALARS p float 1\nLOOKUP_TABLE default\n' + struct.pack('>8f', *range(8)) + b'\n'
        return body
    return head + '\n'.join('%g %g %g' % p for p in pts) + '\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\nPOINT_DATA 8\nSCALARS p float 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n'
put('vtk_legacy', 'hex_ascii.vtk', vtk_legacy(False))
put('vtk_legacy', 'hex_binary.vtk', vtk_legacy(True))
put('vtk_legacy', 'wedge_tet_cell_data.vtk', '# vtk DataFile Version 2.0\nseed\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 7 double\n0 0 0 1 0 0 0 1 0 0 0 1 1 0 1 0 1 1 0.3 0.3 2\nCELLS 2 12\n6 0 1 2 3 4 5\n4 3 4 5 6\nCELL_TYPES 2\n13\n10\nCELL_DATA 2\nSCALARS rho double\nLOOKUP_TABLE default\n1 2\n')
put('vtk_legacy', 'structured_grid.vtk', '# vtk DataFile Version 3.0\nseed\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\nPOINTS 8 float\n' + '\n'.join('%g %g %g' % p for p in [(0,0,0),(1,0,0),(0,1,0),(1,1,0),(0,0,1),(1,0,1),(0,1,1),(1,1,1)]) + '\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n')
p = os.path.join(shared, 'data', 'unstructured', 'PentaHexa.vtk')
if os.path.exists(p):
    put('vtk_legacy', 'PentaHexa.vtk', open(p, 'rb').read())

# VTU: one tetrahedron, ASCII; and the same with base64 binary, zlib-compressed.
def vtu(fmt):
    arrays = {'pts': struct.pack('<12f', 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1), 'conn': struct.pack('<4q', 0, 1, 2, 3),
              'off': struct.pack('<q', 4), 'types': struct.pack('<B', 10), 'p': struct.pack('<4f', 1, 2, 3, 4)}
    def da(name, typ, key, comps=1, ascii_text=''):
        if fmt == 'ascii':
            return '<DataArray type="%s" Name="%s" NumberOfComponents="%d" format="ascii">%s</DataArray>' % (typ, name, comps, ascii_text)
        raw = arrays[key]
        if fmt == 'zlib':
            c = zlib.compress(raw)
            payload = base64.b64encode(struct.pack('<4I', 1, len(raw), len(raw), len(c))).decode() + base64.b64encode(c).decode()
        else:
            payload = base64.b64encode(struct.pack('<I', len(raw)) + raw).decode()
        return '<DataArray type="%s" Name="%s" NumberOfComponents="%d" format="binary">%s</DataArray>' % (typ, name, comps, payload)
    comp = ' compressor="vtkZLibDataCompressor"' if fmt == 'zlib' else ''
    return ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32"%s>'
            '<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1"><PointData Scalars="p">%s</PointData>'
            '<Points>%s</Points><Cells>%s%s%s</Cells></Piece></UnstructuredGrid></VTKFile>\n') % (
        comp, da('p', 'Float32', 'p', 1, '1 2 3 4'), da('Points', 'Float32', 'pts', 3, '0 0 0 1 0 0 0 1 0 0 0 1'),
        da('connectivity', 'Int64', 'conn', 1, '0 1 2 3'), da('offsets', 'Int64', 'off', 1, '4'), da('types', 'UInt8', 'types', 1, '10'))
put('vtu', 'tet_ascii.vtu', vtu('ascii'))
put('vtu', 'tet_binary.vtu', vtu('binary'))
put('vtu', 'tet_zlib.vtu', vtu('zlib'))

# Surfaces: the first byte picks the reader (0 obj, 1 stl, 2 ply).
put('geometry', 'tri.obj', b'\x00v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n')
put('geometry', 'tri_ascii.stl', b'\x01solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n')
put('geometry', 'tri_binary.stl', b'\x01' + b'\0' * 80 + struct.pack('<I', 1) + struct.pack('<12fH', 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0))
put('geometry', 'quad.ply', b'\x02ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n')

# Images: the first byte picks the reader (odd: EXR, even: PNG). Small ones
# written by gridlight itself, when a build is at hand.
# (tests/fuzz/corpus/images/*_exr.bin and *_png.bin hold, after the selector byte, the demo at 8x6
# with Z and N, its PNG, and the demo at 4x3: gridlight render demo -o x.exr
# --set image.width=8 --set image.height=6 --aux, and so on.)
