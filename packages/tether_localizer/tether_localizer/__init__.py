"""Tether-based UAV localization in the reel frame: straight, published catenary and general catenary estimators."""
