#include "io/heat_checkpoint.hpp"

#include "core/error.hpp"
#include "core/petsc_check.hpp"
#include "io/hdf5_file.hpp"

namespace caldera {
namespace {
const char* const kOperatorNames[2] = {"assembled", "matrix_free"};  // OperatorChoice's order
}  // namespace

void writeHeatHistory(MPI_Comm comm, hid_t file, const std::string& path, const HeatHistory& h) {
  int rank = 0;
  CALDERA_MPI(MPI_Comm_rank(comm, &rank));
  long long rows = static_cast<long long>(h.node.size());
  CALDERA_MPI(MPI_Bcast(&rows, 1, MPI_LONG_LONG, 0, comm));
  h5::Id group = h5::createGroup(file, "heat", path);
  h5::writeAttribute(group, "last_dt", h.last_dt, path);
  h5::writeAttribute(group, "have_history", std::int64_t(h.have_history), path);
  h5::writeAttribute(group, "nodal", std::int64_t(h.nodal), path);
  const OperatorChoice& c = h.operator_choice;
  h5::writeAttribute(group, "operator_decisions", std::int64_t(c.decisions), path);
  h5::writeAttribute(group, "operator_last_iterations", std::int64_t(c.lastIterations), path);
  for (int op : {OperatorChoice::Assembled, OperatorChoice::MatrixFree}) {
    const std::string name = kOperatorNames[op];
    h5::writeAttribute(group, name + "_fixed", c.cost[op].fixed, path);
    h5::writeAttribute(group, name + "_per_iteration", c.cost[op].perIteration, path);
    h5::writeAttribute(group, name + "_measured_at", std::int64_t(c.cost[op].measuredAt), path);
  }
  h5::writeAttribute(group, "plastic_heat", h.plastic_heat, path);
  h5::writeAttribute(group, "heat_lag", h.heat_lag, path);
  h5::writeAttribute(group, "heat_lag_steps", h.heat_lag_steps, path);
  if (!h.nodal) return;  // a moving scene's checkpoint: no nodal state (HDF5 has no empty contiguous dataset)
  const hsize_t mine = rank == 0 ? hsize_t(rows) : 0;
  const std::vector<hsize_t> shape{hsize_t(rows)};
  h5::writeRows(group, "node", shape, 0, mine, h.node.data(), path);
  h5::writeRows(group, "theta", shape, 0, mine, h.theta.data(), path);
  h5::writeRows(group, "increment", shape, 0, mine, h.increment.data(), path);
}

HeatHistory readHeatHistory(MPI_Comm, hid_t file, const std::string& path) {
  const std::string where = "checkpoint " + path + ": ";
  if (!h5::exists(file, "heat", path))
    throw InputError(where + "no heat state (group /heat); it was written without heat or by an older Caldera");
  h5::Id group = h5::openGroup(file, "heat", path);
  HeatHistory h;
  h.last_dt = h5::readDoubleAttribute(group, "last_dt", path);
  h.have_history = h5::readIntAttribute(group, "have_history", path) != 0;
  h.nodal = h5::readIntAttribute(group, "nodal", path) != 0;
  OperatorChoice& c = h.operator_choice;
  c.decisions = static_cast<long>(h5::readIntAttribute(group, "operator_decisions", path));
  c.lastIterations = static_cast<int>(h5::readIntAttribute(group, "operator_last_iterations", path));
  for (int op : {OperatorChoice::Assembled, OperatorChoice::MatrixFree}) {
    const std::string name = kOperatorNames[op];
    c.cost[op].fixed = h5::readDoubleAttribute(group, name + "_fixed", path);
    c.cost[op].perIteration = h5::readDoubleAttribute(group, name + "_per_iteration", path);
    c.cost[op].measuredAt = static_cast<long>(h5::readIntAttribute(group, name + "_measured_at", path));
  }
  h.plastic_heat = h5::readDoubleAttribute(group, "plastic_heat", path);
  h.heat_lag = h5::readDoubleAttribute(group, "heat_lag", path);
  h.heat_lag_steps = h5::readIntAttribute(group, "heat_lag_steps", path);
  if (!h.nodal) return h;
  h5::Id node = h5::openDataset(group, "node", path);
  const std::vector<hsize_t> shape = h5::shape(node, path);
  if (shape.size() != 1) throw InputError(where + "heat/node is not one-dimensional (damaged file)");
  const hsize_t rows = shape[0];
  h.node.resize(rows);
  h.theta.resize(rows);
  h.increment.resize(rows);
  h5::readRows(node, 0, rows, h.node.data(), path);
  for (auto [name, values] : {std::pair{"theta", &h.theta}, std::pair{"increment", &h.increment}}) {
    h5::Id dset = h5::openDataset(group, name, path);
    if (h5::shape(dset, path) != shape) throw InputError(where + "heat/" + name + " has the wrong size (damaged file)");
    h5::readRows(dset, 0, rows, values->data(), path);
  }
  for (hsize_t k = 1; k < rows; ++k)
    if (!(h.node[k - 1] < h.node[k])) throw InputError(where + "heat/node is not ascending (damaged file)");
  return h;
}

}  // namespace caldera
