"""Station-keeping capability studies (DNV-ST-0111 style) above the scenario runner."""
