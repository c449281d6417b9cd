// The LibTorch implementations behind the [plugin] functions of procspace/train/autoencoder.hpp; only the
// plugin libprocspace_torch.so compiles and calls them.
#pragma once
#include "procspace/train/autoencoder.hpp"

namespace procspace::train::torch_backend {

Bundle train_autoencoder(const TrainingData& data, const TrainOptions& options,
                         const ProgressCallback& progress);
bool configure_threads(int threads);
double weighted_reconstruction_error(const RowMatrixF& targets, const RowMatrixF& reconstructions,
                                     const Eigen::VectorXf& weights);
RowMatrixF corrupt_inputs(const RowMatrixF& standardized_inputs, int param_dim, DenoiseMode mode,
                          double fraction, uint64_t seed);
std::vector<NamedShape> torch_parameter_shapes(const Architecture& architecture);
RowMatrixF decode_params_with_torch(const Bundle& bundle, const RowMatrixF& latent);

}  // namespace procspace::train::torch_backend
