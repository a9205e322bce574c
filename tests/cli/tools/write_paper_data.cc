// Writes the CSV files the CLI tests calibrate: the paper's experiment 2
// under the measurement-noise reading (frame undetermined, docs/physics.md P3) and
// a well-posed scan (determined). Usage: write_paper_data OUT_DIR
#include <cstdio>
#include <string>

#include "probecal/io/csv.h"
#include "probecal/simulation/simulate.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_paper_data OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  probecal::Dataset data;
  probecal::Status status = probecal::sim::Simulate(
      probecal::sim::PaperTruth(), probecal::sim::PaperPlan(),
      probecal::sim::PaperErrors(2, true, 42), &data);
  if (status.ok()) {
    status = probecal::WriteDatasetCsv(dir + "/paper_exp2_noise.csv", data);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 1;
  }
  return 0;
}
