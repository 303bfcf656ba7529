/* CGNS/HDF5 fixtures for sightline's tests, written with the CGNS library itself (mid-level
 * API, Debian's libcgns-dev 3.4), so the files are laid out as real CGNS writers lay them out.
 *
 * Every case is the same box: 4 unit cubes along x (x = 0..4 m, y, z = 0..1 m), cube i with
 * the extinction coefficient EXT = 0.5 (i + 1) 1/m, Density = 1.2 kg/m3 and
 * Ysoot = 0.01 (i + 1), cell-centred (FlowSolution_t "Solution", GridLocation CellCenter).
 * A ray through the box along x has tau = sum over the cubes of EXT x its length in the cube:
 * the analytic truth of the tests, whatever the cells are.
 *
 *   hexa.cgns   one HEXA_8 section (4 cells), QUAD_4 sections "walls" (16) and "ends" (2), a
 *               ZoneBC with BCWall on "walls" and BCOutflow on "ends".
 *   mixed.cgns  one MIXED section of 16 cells: cube 0 a HEXA_8, cube 1 two PENTA_6, cube 2 six
 *               PYRA_5 around its centre, cube 3 five PYRA_5 and two TETRA_4 (the pyramid on
 *               x = 4 split along its base diagonal); no boundary sections.
 *   ngon.cgns   NGON_n (21 faces) and NFACE_n (4 cells, signed face ids).
 *   two_zones.cgns  the hexa box as two zones of two cubes each (nodes on x = 2 repeated).
 *
 * build: cc -O2 -o /tmp/make_cgns_fixtures tools/make_cgns_fixtures.c -lcgns
 * run:   /tmp/make_cgns_fixtures testdata/cgns      (then hdf2adf hexa.cgns hexa_adf.cgns)
 */
#include <cgnslib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(x) do { if ((x) != CG_OK) { fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, cg_get_error()); exit(1); } } while (0)

/* Grid nodes of cubes x0..x1-1: (nx+1) x 2 x 2, x fastest; plus the centres of the cubes
 * listed in `centres` (ids after the grid nodes). */
static int nx_of;
static int node(int i, int j, int k) { return 1 + i + (nx_of + 1) * (j + 2 * k); }

static void coords(int fn, int b, int z, int x0, int nx, int ncentres, const int *centres) {
    int n = (nx + 1) * 4 + ncentres;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *zz = malloc(n * sizeof *zz);
    int c;
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < 2; j++)
            for (int i = 0; i <= nx; i++) {
                int p = i + (nx + 1) * (j + 2 * k);
                x[p] = x0 + i; y[p] = j; zz[p] = k;
            }
    for (int q = 0; q < ncentres; q++) {
        x[(nx + 1) * 4 + q] = centres[q] + 0.5; y[(nx + 1) * 4 + q] = 0.5; zz[(nx + 1) * 4 + q] = 0.5;
    }
    CHECK(cg_coord_write(fn, b, z, RealDouble, "CoordinateX", x, &c));
    CHECK(cg_coord_write(fn, b, z, RealDouble, "CoordinateY", y, &c));
    CHECK(cg_coord_write(fn, b, z, RealDouble, "CoordinateZ", zz, &c));
    free(x); free(y); free(zz);
}

/* The 8 corners of cube i in CGNS HEXA_8 order. */
static void hex(int i, cgsize_t *h) {
    h[0] = node(i, 0, 0); h[1] = node(i + 1, 0, 0); h[2] = node(i + 1, 1, 0); h[3] = node(i, 1, 0);
    h[4] = node(i, 0, 1); h[5] = node(i + 1, 0, 1); h[6] = node(i + 1, 1, 1); h[7] = node(i, 1, 1);
}

static void solution(int fn, int b, int z, int first, int ncubes, int ncells, const int *cube_of) {
    int s, f;
    double *ext = malloc(ncells * sizeof *ext), *rho = malloc(ncells * sizeof *rho), *ys = malloc(ncells * sizeof *ys);
    for (int c = 0; c < ncells; c++) {
        int cube = first + (cube_of ? cube_of[c] : c);
        ext[c] = 0.5 * (cube + 1); rho[c] = 1.2; ys[c] = 0.01 * (cube + 1);
    }
    (void)ncubes;
    CHECK(cg_sol_write(fn, b, z, "Solution", CellCenter, &s));
    CHECK(cg_field_write(fn, b, z, s, RealDouble, "EXT", ext, &f));
    CHECK(cg_field_write(fn, b, z, s, RealDouble, "Density", rho, &f));
    CHECK(cg_field_write(fn, b, z, s, RealDouble, "Ysoot", ys, &f));
    free(ext); free(rho); free(ys);
}

/* Walls (y = 0, y = 1, z = 0, z = 1 of each cube) and the two ends, as QUAD_4 sections after
 * the cells (element ids from `next`); a ZoneBC naming them. `ends` 0: none, 1: x = x0 only,
 * 2: x = x0 + nx only, 3: both. */
static void boundary(int fn, int b, int z, int nx, int ends, cgsize_t next) {
    cgsize_t *w = malloc(16 * nx * sizeof *w), e[8];
    int s, bc, n = 0, ne = 0;
    for (int i = 0; i < nx; i++) {
        cgsize_t q[4][4] = {
            {node(i, 0, 0), node(i + 1, 0, 0), node(i + 1, 0, 1), node(i, 0, 1)},
            {node(i, 1, 0), node(i, 1, 1), node(i + 1, 1, 1), node(i + 1, 1, 0)},
            {node(i, 0, 0), node(i, 1, 0), node(i + 1, 1, 0), node(i + 1, 0, 0)},
            {node(i, 0, 1), node(i + 1, 0, 1), node(i + 1, 1, 1), node(i, 1, 1)}};
        for (int a = 0; a < 4; a++)
            for (int c = 0; c < 4; c++) w[n++] = q[a][c];
    }
    CHECK(cg_section_write(fn, b, z, "walls", QUAD_4, next, next + 4 * nx - 1, 0, w, &s));
    cgsize_t wr[2] = {next, next + 4 * nx - 1};
    CHECK(cg_boco_write(fn, b, z, "walls", BCWall, PointRange, 2, wr, &bc));
    CHECK(cg_boco_gridlocation_write(fn, b, z, bc, FaceCenter));
    next += 4 * nx;
    if (ends & 1) {
        cgsize_t q[4] = {node(0, 0, 0), node(0, 0, 1), node(0, 1, 1), node(0, 1, 0)};
        memcpy(e + 4 * ne++, q, sizeof q);
    }
    if (ends & 2) {
        cgsize_t q[4] = {node(nx, 0, 0), node(nx, 1, 0), node(nx, 1, 1), node(nx, 0, 1)};
        memcpy(e + 4 * ne++, q, sizeof q);
    }
    if (ne > 0) {
        CHECK(cg_section_write(fn, b, z, "ends", QUAD_4, next, next + ne - 1, 0, e, &s));
        cgsize_t er[2] = {next, next + ne - 1};
        CHECK(cg_boco_write(fn, b, z, "ends", BCOutflow, PointRange, 2, er, &bc));
        CHECK(cg_boco_gridlocation_write(fn, b, z, bc, FaceCenter));
    }
    free(w);
}

/* Offsets (n + 1) of a stream of n elements: MIXED ([type, nodes...], offsets count the type
 * entry) or counted lists ([k, ids...], offsets of the ids once the counts are stripped). */
static cgsize_t *offsets_of(const cgsize_t *stream, int n, int mixed) {
    cgsize_t *o = malloc((n + 1) * sizeof *o), at = 0, out = 0;
    o[0] = 0;
    for (int e = 0; e < n; e++) {
        int k;
        if (mixed) {
            CHECK(cg_npe((CGNS_ENUMT(ElementType_t))stream[at], &k));
            at += 1 + k; out += 1 + k;
        } else {
            k = (int)stream[at];
            at += 1 + k; out += k;
        }
        o[e + 1] = out;
    }
    return o;
}

/* A counted stream [k, ids...] without its counts. */
static cgsize_t *strip(const cgsize_t *stream, int n) {
    cgsize_t *o = malloc(1024 * sizeof *o), at = 0, out = 0;
    for (int e = 0; e < n; e++) {
        int k = (int)stream[at++];
        for (int q = 0; q < k; q++) o[out++] = stream[at++];
    }
    return o;
}

static int open_base(const char *dir, const char *name, int *b) {
    char path[1024];
    int fn;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    CHECK(cg_set_file_type(CG_FILE_HDF5));
    CHECK(cg_open(path, CG_MODE_WRITE, &fn));
    CHECK(cg_base_write(fn, "Base", 3, 3, b));
    return fn;
}

static void hexa_zone(int fn, int b, const char *name, int x0, int nx, int ends) {
    int z, s;
    cgsize_t size[3] = {(nx + 1) * 4, nx, 0};
    nx_of = nx;
    CHECK(cg_zone_write(fn, b, name, size, Unstructured, &z));
    coords(fn, b, z, x0, nx, 0, NULL);
    cgsize_t *conn = malloc(8 * nx * sizeof *conn);
    for (int i = 0; i < nx; i++) hex(i, conn + 8 * i);
    CHECK(cg_section_write(fn, b, z, "cells", HEXA_8, 1, nx, 0, conn, &s));
    free(conn);
    solution(fn, b, z, x0, nx, nx, NULL);
    boundary(fn, b, z, nx, ends, nx + 1);
}

int main(int argc, char **argv) {
    const char *dir = argc > 1 ? argv[1] : ".";
    int b, fn, z, s;

    /* hexa.cgns */
    fn = open_base(dir, "hexa.cgns", &b);
    hexa_zone(fn, b, "box", 0, 4, 3);
    CHECK(cg_close(fn));

    /* two_zones.cgns */
    fn = open_base(dir, "two_zones.cgns", &b);
    hexa_zone(fn, b, "left", 0, 2, 1);
    hexa_zone(fn, b, "right", 2, 2, 2);
    CHECK(cg_close(fn));

    /* mixed.cgns: centres of cubes 2 and 3 are extra nodes 21 and 22. */
    {
        int centres[2] = {2, 3};
        cgsize_t size[3] = {22, 16, 0};
        cgsize_t conn[256];
        int cube_of[16], n = 0, c = 0;
        nx_of = 4;
        fn = open_base(dir, "mixed.cgns", &b);
        CHECK(cg_zone_write(fn, b, "box", size, Unstructured, &z));
        coords(fn, b, z, 0, 4, 2, centres);
        /* cube 0: a hexahedron */
        conn[n++] = HEXA_8; hex(0, conn + n); n += 8; cube_of[c++] = 0;
        /* cube 1: two prisms, axis along y, split by the plane through (1,*,0) and (2,*,1) */
        {
            int a0 = node(1, 0, 0), a1 = node(2, 0, 0), a2 = node(2, 0, 1), a3 = node(1, 0, 1);
            int b0 = node(1, 1, 0), b1 = node(2, 1, 0), b2 = node(2, 1, 1), b3 = node(1, 1, 1);
            cgsize_t p1[6] = {b0, b1, b2, a0, a1, a2}, p2[6] = {b0, b2, b3, a0, a2, a3};
            conn[n++] = PENTA_6; memcpy(conn + n, p1, sizeof p1); n += 6; cube_of[c++] = 1;
            conn[n++] = PENTA_6; memcpy(conn + n, p2, sizeof p2); n += 6; cube_of[c++] = 1;
        }
        /* cubes 2 and 3: six pyramids on the faces, apex at the centre */
        for (int cube = 2; cube <= 3; cube++) {
            cgsize_t h[8];
            int apex = 21 + (cube - 2);
            hex(cube, h);
            /* outward faces of the hexahedron (corner indices), each a pyramid base */
            int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
            for (int q = 0; q < 6; q++) {
                if (cube == 3 && q == 3) {
                    /* the base on x = 4 split into two tetrahedra */
                    cgsize_t t1[4] = {h[f[q][0]], h[f[q][2]], h[f[q][1]], apex};
                    cgsize_t t2[4] = {h[f[q][0]], h[f[q][3]], h[f[q][2]], apex};
                    conn[n++] = TETRA_4; memcpy(conn + n, t1, sizeof t1); n += 4; cube_of[c++] = cube;
                    conn[n++] = TETRA_4; memcpy(conn + n, t2, sizeof t2); n += 4; cube_of[c++] = cube;
                    continue;
                }
                conn[n++] = PYRA_5;
                for (int k = 3; k >= 0; k--) conn[n++] = h[f[q][k]]; /* base normal to the apex */
                conn[n++] = apex;
                cube_of[c++] = cube;
            }
        }
        CHECK(cg_poly_section_write(fn, b, z, "cells", MIXED, 1, c, 0, conn, offsets_of(conn, c, 1), &s));
        solution(fn, b, z, 0, 4, c, cube_of);
        CHECK(cg_close(fn));
    }

    /* ngon.cgns: 21 faces (NGON_n, ids 1..21) and 4 cells (NFACE_n, ids 22..25). */
    {
        cgsize_t size[3] = {20, 4, 0};
        cgsize_t faces[21 * 5], cells[4 * 7];
        int nf = 0, n = 0, owner[21], neigh[21];
        nx_of = 4;
        fn = open_base(dir, "ngon.cgns", &b);
        CHECK(cg_zone_write(fn, b, "box", size, Unstructured, &z));
        coords(fn, b, z, 0, 4, 0, NULL);
        for (int x = 0; x <= 4; x++) { /* x-faces, normal +x */
            faces[n++] = 4;
            faces[n++] = node(x, 0, 0); faces[n++] = node(x, 1, 0); faces[n++] = node(x, 1, 1); faces[n++] = node(x, 0, 1);
            owner[nf] = x - 1; neigh[nf] = x < 4 ? x : -1; nf++;
        }
        for (int i = 0; i < 4; i++) {
            cgsize_t q[4][4] = {
                {node(i, 0, 0), node(i + 1, 0, 0), node(i + 1, 0, 1), node(i, 0, 1)},
                {node(i, 1, 0), node(i, 1, 1), node(i + 1, 1, 1), node(i + 1, 1, 0)},
                {node(i, 0, 0), node(i, 1, 0), node(i + 1, 1, 0), node(i + 1, 0, 0)},
                {node(i, 0, 1), node(i + 1, 0, 1), node(i + 1, 1, 1), node(i, 1, 1)}};
            for (int a = 0; a < 4; a++) {
                faces[n++] = 4;
                for (int k = 0; k < 4; k++) faces[n++] = q[a][k];
                owner[nf] = i; neigh[nf] = -1; nf++;
            }
        }
        CHECK(cg_poly_section_write(fn, b, z, "faces", NGON_n, 1, nf, 0, strip(faces, nf), offsets_of(faces, nf, 0), &s));
        n = 0;
        for (int c = 0; c < 4; c++) {
            cells[n++] = 6;
            for (int f = 0; f < nf; f++) {
                /* outward (+) for the cell on the normal's back side, inward (-) otherwise */
                if (neigh[f] == c) cells[n++] = -(f + 1);
                else if (owner[f] == c || (owner[f] == -1 && neigh[f] == c)) cells[n++] = f + 1;
            }
        }
        /* face 0 (x = 0) has no owner: it belongs to cell 0 with its normal pointing in. */
        CHECK(cg_poly_section_write(fn, b, z, "cells", NFACE_n, nf + 1, nf + 4, 0, strip(cells, 4), offsets_of(cells, 4, 0), &s));
        solution(fn, b, z, 0, 4, 4, NULL);
        CHECK(cg_close(fn));
    }
    printf("wrote hexa.cgns, two_zones.cgns, mixed.cgns, ngon.cgns in %s\n", dir);
    return 0;
}
