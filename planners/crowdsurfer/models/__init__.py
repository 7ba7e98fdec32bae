"""CrowdSurfer's networks: VQ-VAE over trajectories, perception encoder, conditional PixelCNN."""

from .perception import PerceptionNet
from .pixelcnn import ConditionalPixelCNN
from .vqvae import TrajectoryVQVAE

__all__ = ["ConditionalPixelCNN", "PerceptionNet", "TrajectoryVQVAE"]
