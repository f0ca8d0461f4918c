from glob import glob

from setuptools import find_packages, setup

package_name = 'emobot_selector'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['data/*.csv']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='EMOBOT developers',
    maintainer_email='emobot@example.org',
    description=('The EMOBOT action-selection matrix, its reinforcement learning and the human '
                 'trainer reward.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'selector_node = emobot_selector.node:main',
            'matrix_dump = emobot_selector.matrix_dump:main',
            'teleop_reward = emobot_selector.teleop_reward_node:main',
        ],
    },
)
