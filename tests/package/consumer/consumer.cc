// Uses the installed library: parse a dataset from memory and summarise it.
#include <cstdio>

#include "probecal/dataset.h"
#include "probecal/io/csv.h"

int main() {
  probecal::Dataset dataset;
  const probecal::Status status = probecal::ParseDatasetCsv(
      "sx,sy,sz,px,py,pz\n1,2,3,0.05,0,0\n4,5,6,0,0.05,0\n", "inline",
      &dataset);
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message().c_str());
    return 1;
  }
  const probecal::DatasetSummary summary = probecal::Summarize(dataset);
  std::printf("consumer: %zu points\n", summary.num_points);
  return summary.num_points == 2 ? 0 : 1;
}
