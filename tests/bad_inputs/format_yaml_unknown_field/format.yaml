tourque: tau{i}
