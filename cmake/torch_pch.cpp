// Carrier for the shared <torch/torch.h> precompiled header; holds no code.
