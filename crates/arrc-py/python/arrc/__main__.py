"""``python -m arrc`` prints the version and the presets."""

import arrc

print(f"arrc {arrc.__version__}; scenario presets: {', '.join(arrc.presets())}")
