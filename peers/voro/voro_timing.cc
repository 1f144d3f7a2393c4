// voro++ (0.4.6, Debian's libvoro++) on one frame, the computation alone: the frame's points
// (id x y z in mm, the input of the voro++ command line) are read once, then each repetition
// builds the container (the block count guessed as the command line does, by pre_container)
// and computes every cell's volume. Prints the fastest and the median repetition and the
// volume sum, beside which granclust's `voronoi_timing --caging FILE` times its caging
// criterion (docs/benchmarks.md, "Criteria").
//
//   g++ -O2 -o voro_timing peers/voro/voro_timing.cc -lvoro++ -I/usr/include/voro++
//   ./voro_timing FILE [XMIN XMAX YMIN YMAX ZMIN ZMAX = -20 20 -15 15 -15 15] [REPS = 7]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "voro++.hh"

using namespace voro;

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE [XMIN XMAX YMIN YMAX ZMIN ZMAX] [REPS]\n", argv[0]);
        return 2;
    }
    double b[6] = {-20, 20, -15, 15, -15, 15};
    if (argc >= 8)
        for (int k = 0; k < 6; k++) b[k] = std::atof(argv[2 + k]);
    int reps = argc >= 9 ? std::atoi(argv[8]) : 7;
    std::FILE *f = std::fopen(argv[1], "r");
    if (!f) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    std::vector<int> id;
    std::vector<double> x, y, z;
    int i;
    double px, py, pz;
    while (std::fscanf(f, "%d %lf %lf %lf", &i, &px, &py, &pz) == 4) {
        id.push_back(i);
        x.push_back(px);
        y.push_back(py);
        z.push_back(pz);
    }
    std::fclose(f);
    std::vector<double> times;
    double sum = 0;
    for (int r = 0; r < reps; r++) {
        auto t0 = std::chrono::steady_clock::now();
        pre_container pcon(b[0], b[1], b[2], b[3], b[4], b[5], false, false, false);
        for (size_t k = 0; k < id.size(); k++) pcon.put(id[k], x[k], y[k], z[k]);
        int nx, ny, nz;
        pcon.guess_optimal(nx, ny, nz);
        container con(b[0], b[1], b[2], b[3], b[4], b[5], nx, ny, nz, false, false, false, 8);
        pcon.setup(con);
        c_loop_all vl(con);
        voronoicell c;
        sum = 0;
        if (vl.start()) do {
                if (con.compute_cell(c, vl)) sum += c.volume();
            } while (vl.inc());
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    std::printf("voro++ %zu points: fastest %.1f ms, median %.1f ms of %d; volume sum %.6f mm3\n",
                id.size(), 1e3 * times[0], 1e3 * times[times.size() / 2], reps, sum);
    return 0;
}
