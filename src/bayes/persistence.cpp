// save() and load() of the bayes module's learned state (Discretizer prototypes, NaiveBayesNet
// CPTs) through cv::FileStorage. Every malformed input becomes an InvalidArgument.
#include <sensorimotor/bayes/discretizer.hpp>
#include <sensorimotor/bayes/naive_bayes_net.hpp>

#include <sensorimotor/core/storage.hpp>
#include <sensorimotor/core/validate.hpp>

#include <opencv2/core/persistence.hpp>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace sensorimotor {
namespace {

constexpr const char* kDiscretizerFormat = "sensorimotor.Discretizer";
constexpr const char* kNetFormat = "sensorimotor.NaiveBayesNet";

// A sequence node (XML writes an empty sequence as an empty element: a present NONE node).
std::size_t sequence_size(const cv::FileNode& node, const std::string& name, const char* function) {
  if (node.isNone() && !node.empty()) return 0;
  if (!node.isSeq()) check::fail(function, name, "must be a sequence", node.empty() ? "none" : "another node");
  return node.size();
}

double read_real(const cv::FileNode& node, const std::string& name, const char* function) {
  if (node.empty() || !(node.isReal() || node.isInt())) check::fail(function, name, "must be a number", "another node");
  return static_cast<double>(node);
}

// A 1 × n row of reals written as a plain sequence.
std::vector<double> read_reals(const cv::FileNode& node, const std::string& name, const char* function, std::size_t max) {
  const std::size_t n = sequence_size(node, name, function);
  if (n > max) check::fail(function, name, "must hold at most " + std::to_string(max) + " numbers", std::to_string(n));
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = read_real(node[static_cast<int>(i)], name + "[" + std::to_string(i) + "]", function);
  return out;
}

// A rows × cols matrix of reals written as a sequence of rows.
Eigen::MatrixXd read_matrix(const cv::FileNode& node, Eigen::Index rows, Eigen::Index cols, const std::string& name,
                            const char* function) {
  if (sequence_size(node, name, function) != static_cast<std::size_t>(rows)) {
    check::fail(function, name, "must be a sequence of " + std::to_string(rows) + " rows", std::to_string(node.size()) + " rows");
  }
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const std::string row_name = name + "[" + std::to_string(r) + "]";
    const std::vector<double> row = read_reals(node[static_cast<int>(r)], row_name, function, static_cast<std::size_t>(cols));
    if (row.size() != static_cast<std::size_t>(cols)) {
      check::fail(function, row_name, "must hold " + std::to_string(cols) + " numbers", std::to_string(row.size()));
    }
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = row[static_cast<std::size_t>(c)];
  }
  return m;
}

void write_reals(cv::FileStorage& fs, const double* v, Eigen::Index n) {
  fs << "[";
  for (Eigen::Index i = 0; i < n; ++i) fs << v[i];
  fs << "]";
}

template <typename Matrix>
void write_matrix(cv::FileStorage& fs, const Matrix& m) {
  fs << "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    fs << "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) fs << m(r, c);
    fs << "]";
  }
  fs << "]";
}

}  // namespace

void Discretizer::save(const std::string& path) const {
  cv::FileStorage fs;
  detail::storage::open_for_writing(fs, path, "Discretizer::save");
  fs << "format" << kDiscretizerFormat;
  fs << "version" << format_version;
  fs << "prototypes" << "[";
  for (const std::vector<double>& p : prototypes_) write_reals(fs, p.data(), static_cast<Eigen::Index>(p.size()));
  fs << "]";
  fs.release();
}

Discretizer Discretizer::load(const std::string& path) {
  constexpr const char* fn = "Discretizer::load";
  cv::FileStorage fs;
  detail::storage::open_for_reading(fs, path, fn);
  try {
    detail::storage::check_header(fs, kDiscretizerFormat, format_version, fn);
    const cv::FileNode node = fs["prototypes"];
    const std::size_t n = sequence_size(node, "prototypes", fn);
    if (n < 1 || n > max_features) {
      check::fail(fn, "prototypes", "must hold 1 to " + std::to_string(max_features) + " features", std::to_string(n));
    }
    std::vector<std::vector<double>> prototypes(n);
    for (std::size_t i = 0; i < n; ++i) {
      prototypes[i] = read_reals(node[static_cast<int>(i)], "prototypes[" + std::to_string(i) + "]", fn, max_levels);
    }
    check_prototypes(prototypes, fn);
    return Discretizer(std::move(prototypes));
  } catch (const cv::Exception& e) {
    check::fail(fn, "path", "must name a well-formed discretizer file", "'" + path + "' (" + e.what() + ")");
  }
}

void NaiveBayesNet::save(const std::string& path) const {
  cv::FileStorage fs;
  detail::storage::open_for_writing(fs, path, "NaiveBayesNet::save");
  fs << "format" << kNetFormat;
  fs << "version" << format_version;
  fs << "levels" << "[";
  for (const Eigen::MatrixXd& m : o_given_b_) fs << static_cast<int>(m.cols());
  fs << "]";
  fs << "prior" << prior_;
  fs << "b_given_object" << "[";
  for (const Eigen::Matrix2d& m : b_given_object_) write_matrix(fs, m);
  fs << "]";
  fs << "o_given_b" << "[";
  for (const Eigen::MatrixXd& m : o_given_b_) write_matrix(fs, m);
  fs << "]";
  fs.release();
}

NaiveBayesNet NaiveBayesNet::load(const std::string& path) {
  constexpr const char* fn = "NaiveBayesNet::load";
  cv::FileStorage fs;
  detail::storage::open_for_reading(fs, path, fn);
  try {
    detail::storage::check_header(fs, kNetFormat, format_version, fn);
    const cv::FileNode levels_node = fs["levels"];
    const std::size_t F = sequence_size(levels_node, "levels", fn);
    if (F < 1 || F > max_features) check::fail(fn, "levels", "must hold 1 to " + std::to_string(max_features) + " features", std::to_string(F));
    std::vector<int> levels(F);
    for (std::size_t i = 0; i < F; ++i) {
      const cv::FileNode k = levels_node[static_cast<int>(i)];
      if (k.empty() || !k.isInt()) check::fail(fn, "levels[" + std::to_string(i) + "]", "must be an integer", "another node");
      levels[i] = static_cast<int>(k);
      if (levels[i] < 2 || levels[i] > max_levels) {
        check::fail(fn, "levels[" + std::to_string(i) + "]", "must be in [2, " + std::to_string(max_levels) + "]", std::to_string(levels[i]));
      }
    }
    NaiveBayesNet net(levels);
    const double prior = read_real(fs["prior"], "prior", fn);
    check::in_range(prior, 0.0, 1.0, fn, "prior");
    net.set_prior(prior);
    const cv::FileNode b_node = fs["b_given_object"], o_node = fs["o_given_b"];
    if (sequence_size(b_node, "b_given_object", fn) != F) {
      check::fail(fn, "b_given_object", "must hold " + std::to_string(F) + " tables", std::to_string(b_node.size()));
    }
    if (sequence_size(o_node, "o_given_b", fn) != F) {
      check::fail(fn, "o_given_b", "must hold " + std::to_string(F) + " tables", std::to_string(o_node.size()));
    }
    for (std::size_t i = 0; i < F; ++i) {
      const std::string b_name = "b_given_object[" + std::to_string(i) + "]", o_name = "o_given_b[" + std::to_string(i) + "]";
      const Eigen::MatrixXd b = read_matrix(b_node[static_cast<int>(i)], 2, 2, b_name, fn);
      const Eigen::MatrixXd o = read_matrix(o_node[static_cast<int>(i)], 2, levels[i], o_name, fn);
      check_cpt(b, 2, fn, b_name);
      check_cpt(o, levels[i], fn, o_name);
      net.b_given_object_[i] = b;
      net.o_given_b_[i] = o;
      net.tabulate(i);
    }
    return net;
  } catch (const cv::Exception& e) {
    check::fail(fn, "path", "must name a well-formed naive-Bayes net file", "'" + path + "' (" + e.what() + ")");
  }
}

}  // namespace sensorimotor
