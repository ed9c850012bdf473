# Blocks CT: 256^3 at 2 mm centred on 0; 0 HU body box 300 (x) x 400 (y) x 200 (z) mm in -1000 HU air,
# a 1200 HU block x [10,70] y [-100,100] z [-80,-40] mm (voxel-aligned, off-centre).
import struct, sys
n = 256
def rng(lo, hi):  # voxels whose centre -255+2i lies in (lo, hi)
    return [i for i in range(n) if lo < -255 + 2 * i < hi]
bx, by, bz = rng(-150, 150), rng(-200, 200), rng(-100, 100)
kx, ky, kz = rng(10, 70), rng(-100, 100), rng(-80, -40)
air = struct.pack('<h', -1000); water = struct.pack('<h', 0); bone = struct.pack('<h', 1200)
def row(kind):
    r = bytearray(air * n)
    for i in bx: r[2*i:2*i+2] = water
    if kind == 2:
        for i in kx: r[2*i:2*i+2] = bone
    return bytes(r)
air_row, body_row, block_row = bytes(air * n), row(1), row(2)
out = open('blocks.raw', 'wb')
sy, sz, kys, kzs = set(by), set(bz), set(ky), set(kz)
for k in range(n):
    for j in range(n):
        if j in sy and k in sz:
            out.write(block_row if (j in kys and k in kzs) else body_row)
        else:
            out.write(air_row)
out.close()
open('blocks.mhd', 'w').write("""ObjectType = Image
NDims = 3
BinaryData = True
BinaryDataByteOrderMSB = False
TransformMatrix = 1 0 0 0 1 0 0 0 1
Offset = -255 -255 -255
ElementSpacing = 2 2 2
DimSize = 256 256 256
ElementType = MET_SHORT
ElementDataFile = blocks.raw
""")
